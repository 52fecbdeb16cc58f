//! The log categories every FMU declares in its modelDescription.xml. The
//! build script includes this file to write the XML, and the runtime logs under
//! exactly these names, so the two cannot disagree.

/// Name and description of each category, in the order of [`LogCategory`].
pub const LOG_CATEGORIES: [(&str, &str); CATEGORY_COUNT + 1] = [
    (
        "logStatusError",
        "Calls that return fmi2Error or fmi2Fatal, and why (always on)",
    ),
    (
        "logStatusWarning",
        "Calls that return fmi2Warning or fmi2Discard, and why (always on)",
    ),
    ("logCalls", "Every FMI function call with its arguments"),
    (
        "logEvents",
        "Model events: hysteresis branch switches and similar",
    ),
    (
        "logRangeWarnings",
        "Inputs or results leaving the range the model is valid for, once per excursion (on unless switched off)",
    ),
    (
        "logAll",
        "Every category above (fmi2SetDebugLogging with this name turns all on)",
    ),
];

/// The categories [`LogCategory`] names: all declared ones but `logAll`.
pub const CATEGORY_COUNT: usize = 5;

/// A declared category; its discriminant indexes [`LOG_CATEGORIES`].
#[allow(dead_code)] // the build script includes this file and uses only the table
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCategory {
    StatusError = 0,
    StatusWarning = 1,
    Calls = 2,
    Events = 3,
    RangeWarnings = 4,
}
