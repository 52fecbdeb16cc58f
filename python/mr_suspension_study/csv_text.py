"""`ride.csv` as `cargo fmu ride` writes it (src/bin/fmu/ride/csv.rs): the study's coordinates, then
the KPIs at full precision in Rust's notation, in the study's order; and one more column, `error`,
empty for a run that completed, holding the error of one that did not (whose KPIs are then empty)."""

from __future__ import annotations

from .study import RunPoint, Study

FILE = "ride.csv"
COORDINATES = ("road_class", "speed", "controller", "control", "seed")
ERROR = "error"


def rust_float(x: float) -> str:
    """Rust's `{:?}` of an f64: the shortest digits that read back to the same double, as Python's
    repr, with Rust's exponent (`1e-5`, `1e16`) and names of the non-finite values."""
    if x != x:
        return "NaN"
    if x in (float("inf"), float("-inf")):
        return "inf" if x > 0 else "-inf"
    text = repr(float(x))
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def quoted(field: str) -> str:
    """A field as RFC 4180 wants it where it holds a comma, a quote or a line end."""
    if any(c in field for c in ',"\n\r'):
        return '"' + field.replace('"', '""') + '"'
    return field


def text(study: Study, results: list[tuple[RunPoint, list[float] | None, str | None]]) -> str:
    """`results`: each run's point and its KPIs, or None and its error, in the study's order."""
    lines = [",".join([*COORDINATES, *study.kpis, ERROR])]
    for p, kpis, error in results:
        c = study.controllers[p.controller]
        row = [
            study.road_classes[p.road_class],
            rust_float(study.speeds[p.speed]),
            quoted(c.name),
            str(c.control),
            str(study.seeds[p.seed]),
        ]
        row += [rust_float(x) for x in kpis] if kpis is not None else [""] * len(study.kpis)
        row.append(quoted(error or ""))
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"
