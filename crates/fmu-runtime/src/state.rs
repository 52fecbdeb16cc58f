//! The byte format of a saved FMU state. A state is always kept serialized, so
//! fmi2GetFMUstate and fmi2SerializeFMUstate share one format that does not
//! depend on memory layout: a state saved in one process restores in another.
//!
//! Layout (all little-endian): magic `MRFMUSTA`, format version (u32), GUID
//! (u32 length + UTF-8), then the runtime's fields and the model's hidden
//! state as written by `Instance::save` and `Model::save`, then an end marker.

use std::fmt;

pub const MAGIC: &[u8; 8] = b"MRFMUSTA";
pub const FORMAT_VERSION: u32 = 3;
const END_MARKER: u32 = 0x454e_4421;

#[derive(Debug, Clone, PartialEq)]
pub enum StateError {
    Truncated,
    BadMagic,
    UnsupportedVersion(u32),
    WrongModel {
        expected: String,
        found: String,
    },
    /// Saved by an instance of the other interface (names: saved, this one).
    WrongInterface(&'static str, &'static str),
    Invalid(&'static str),
    TrailingBytes(usize),
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StateError::Truncated => write!(f, "the serialized state is truncated"),
            StateError::BadMagic => write!(f, "the bytes are not a serialized FMU state of ours"),
            StateError::UnsupportedVersion(v) => {
                write!(
                    f,
                    "serialized state format version {v} is not supported (this FMU writes {FORMAT_VERSION})"
                )
            }
            StateError::WrongModel { expected, found } => {
                write!(
                    f,
                    "the state belongs to the FMU with GUID {found}, not {expected}"
                )
            }
            StateError::WrongInterface(saved, this) => write!(
                f,
                "the state was saved by a {saved} instance; this instance is {this}"
            ),
            StateError::Invalid(what) => write!(f, "the serialized state holds an invalid {what}"),
            StateError::TrailingBytes(n) => {
                write!(f, "{n} unexpected bytes after the serialized state")
            }
        }
    }
}

#[derive(Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    pub fn new(guid: &str) -> Self {
        let mut w = Self {
            bytes: Vec::with_capacity(512),
        };
        w.bytes.extend_from_slice(MAGIC);
        w.u32(FORMAT_VERSION);
        w.str(guid);
        w
    }
    pub fn u8(&mut self, x: u8) {
        self.bytes.push(x);
    }
    pub fn bool(&mut self, x: bool) {
        self.u8(x as u8);
    }
    pub fn u32(&mut self, x: u32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn i32(&mut self, x: i32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn u64(&mut self, x: u64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn f64(&mut self, x: f64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn option_f64(&mut self, x: Option<f64>) {
        self.bool(x.is_some());
        self.f64(x.unwrap_or(0.0));
    }
    pub fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.bytes.extend_from_slice(s.as_bytes());
    }
    pub fn finish(mut self) -> Vec<u8> {
        self.u32(END_MARKER);
        self.bytes
    }
}

pub struct StateReader<'a> {
    bytes: &'a [u8],
}

impl<'a> StateReader<'a> {
    /// Checks the header and that the state belongs to the model with `guid`.
    pub fn new(bytes: &'a [u8], guid: &str) -> Result<Self, StateError> {
        let mut r = Self { bytes };
        if r.take(MAGIC.len())? != MAGIC {
            return Err(StateError::BadMagic);
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(StateError::UnsupportedVersion(version));
        }
        let found = r.string()?;
        if found != guid {
            return Err(StateError::WrongModel {
                expected: guid.into(),
                found,
            });
        }
        Ok(r)
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        if self.bytes.len() < n {
            return Err(StateError::Truncated);
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }
    pub fn u8(&mut self) -> Result<u8, StateError> {
        Ok(self.take(1)?[0])
    }
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(StateError::Invalid("Boolean")),
        }
    }
    pub fn u32(&mut self) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn i32(&mut self) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// A Real that must be finite (every Real of a good state is).
    pub fn finite_f64(&mut self) -> Result<f64, StateError> {
        let x = self.f64()?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(StateError::Invalid("non-finite Real"))
        }
    }
    pub fn option_f64(&mut self) -> Result<Option<f64>, StateError> {
        let present = self.bool()?;
        let x = self.f64()?;
        if !present {
            Ok(None)
        } else if x.is_finite() {
            Ok(Some(x))
        } else {
            Err(StateError::Invalid("non-finite Real"))
        }
    }
    pub fn string(&mut self) -> Result<String, StateError> {
        let n = self.u32()? as usize;
        let bytes = self.take(n)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| StateError::Invalid("string"))
    }
    pub fn finish(mut self) -> Result<(), StateError> {
        if self.u32()? != END_MARKER {
            return Err(StateError::Invalid("end marker"));
        }
        if !self.bytes.is_empty() {
            return Err(StateError::TrailingBytes(self.bytes.len()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_rejections() {
        let mut w = StateWriter::new("{g}");
        w.f64(1.5);
        w.option_f64(None);
        w.option_f64(Some(-2.0));
        w.i32(-7);
        w.bool(true);
        w.str("é");
        let bytes = w.finish();

        let mut r = StateReader::new(&bytes, "{g}").unwrap();
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.option_f64().unwrap(), None);
        assert_eq!(r.option_f64().unwrap(), Some(-2.0));
        assert_eq!(r.i32().unwrap(), -7);
        assert!(r.bool().unwrap());
        assert_eq!(r.string().unwrap(), "é");
        r.finish().unwrap();

        assert!(matches!(
            StateReader::new(&bytes, "{other}"),
            Err(StateError::WrongModel { .. })
        ));
        assert_eq!(
            StateReader::new(&bytes[..5], "{g}").err(),
            Some(StateError::Truncated)
        );
        let mut bad = bytes.clone();
        bad[0] = b'X';
        assert_eq!(
            StateReader::new(&bad, "{g}").err(),
            Some(StateError::BadMagic)
        );
        let mut newer = bytes.clone();
        newer[8] = 9;
        assert_eq!(
            StateReader::new(&newer, "{g}").err(),
            Some(StateError::UnsupportedVersion(9))
        );
        // Every truncation of a good state is refused, never misread.
        for n in 0..bytes.len() {
            let outcome = StateReader::new(&bytes[..n], "{g}").and_then(|mut r| {
                r.f64()?;
                r.option_f64()?;
                r.option_f64()?;
                r.i32()?;
                r.bool()?;
                r.string()?;
                r.finish()
            });
            assert!(outcome.is_err(), "truncation at {n} accepted");
        }
    }
}
