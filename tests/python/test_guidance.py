"""The numbers the user guidance quotes (README.md, "Before you trust the numbers", and each
FMU's documentation, modelDescription/<Model>.html) are the ones the packaged FMUs give:
guidance_studies.py measures them again, and each is looked for, as the documents write it,
in the documents that quote it. The README's examples of that section run as written."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import guidance_studies as studies
from conftest import REPO_ROOT

README = (REPO_ROOT / "README.md").read_text()
DAMPER_HTML = (REPO_ROOT / "modelDescription" / "MRDamper.html").read_text()
CAR_HTML = (REPO_ROOT / "modelDescription" / "QuarterCar.html").read_text()


def flat(text: str) -> str:
    """Whitespace runs as one space, so that a phrase may break across lines."""
    return " ".join(text.split())


def quoted(documents: dict[str, str], phrases: list[str]) -> None:
    missing = [(name, p) for name, text in documents.items() for p in phrases if p not in flat(text)]
    assert not missing, f"the documents no longer quote what the FMUs give: {missing}"


def test_tire_force_lag_is_quoted():
    for h in (1e-3, 1e-2):
        lag = studies.tire_lag(h)
        quoted({"README": README, "QuarterCar.html": CAR_HTML},
               [f"{lag.recorded_peak:.0f} N instead of {lag.true_peak:.0f} N"])
        # "a_s ... right at their times", "... is exact": the unlocked a_s has no direct
        # dependence, and the tire force from the recorded states is the FMU's own.
        assert lag.a_s_worst <= 1e-9
        assert lag.post_computed_worst <= 1e-6
        assert lag.recorded_peak < lag.true_peak


def test_bump_v_m_start_table_is_quoted():
    for v_m_start in (0.0, 0.1, 0.3):
        run = studies.bump_v_m_start(v_m_start)
        cells = [f"{v_m_start:g}", f"{run.peak_a_s:.2f}", f"{run.v_m_after_bump:.3f}"]
        quoted({"README": README}, ["| " + " | ".join(cells) + " |"])
        quoted({"QuarterCar.html": CAR_HTML}, ["<tr><td>" + "</td><td>".join(cells) + "</td></tr>"])
        # "|v_rel| reaches 1 m/s, five times the range the damper was fitted on"
        assert 0.95 < run.peak_v_rel < 1.1


def test_damper_lag_is_quoted():
    lag = studies.damper_lag()
    phrases = [f"up to {lag.same_row_worst:.0f} N (of a {lag.peak_force:.0f} N peak)",
               f"agrees to {lag.shifted_worst:.3f} N"]
    quoted({"README": README, "MRDamper.html": DAMPER_HTML}, phrases)
    # "the recorded local a is always 0 and v_m_raw is |v| of the row before"
    assert lag.recorded_a_max == 0.0 and lag.true_a_max > 1.0
    assert lag.v_m_raw_minus_abs_v == 0.0


def test_stroke_centring_is_quoted():
    c = studies.stroke_centring()
    zero, centred, true = c["zero"], c["centred"], c["true"]
    phrases = [f"starts {true.x_start * 1e3:.2f} mm off centre",
               f"runs from {zero.x_min * 1e3:.1f} to {zero.x_max * 1e3:.1f} mm",
               f"comes out {(1 - zero.v_m_ratio) * 100:.1f} % low",
               f"gives {centred.x_start * 1e3:.2f} mm"]
    quoted({"README": README, "MRDamper.html": DAMPER_HTML}, phrases)
    assert abs(centred.v_m_ratio - 1) < 1e-3, "centred: v_m within 0.1 %"


def percent(ratio: float) -> str:
    """A ratio's deviation from 1 as the documents write it: 8.4 %, -0.1 %."""
    return f"{(ratio - 1) * 100:.1f} %"


def test_noise_advice_is_quoted():
    n = studies.stroke_noise()
    noisy, filtered, derived = n["noisy"], n["pre-filtered"], n["noisy with dv/dt"]
    for name, text, v_m in (("README", README, "`v_m`"), ("MRDamper.html", DAMPER_HTML, "<code>v_m</code>")):
        quoted({name: text}, [f"raises {v_m} by {percent(noisy.v_m_ratio)}",
                              f"{percent(filtered.v_m_ratio)}",
                              f"{noisy.force_rms_error:.0f} N",
                              f"{filtered.force_rms_error:.0f} N",
                              f"({percent(derived.v_m_ratio)})",
                              f"({derived.force_rms_error:.0f} N)"])
    assert filtered.force_rms_error < noisy.force_rms_error / 3


def readme_guidance_blocks():
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    bump = [b for b in blocks if "simulate_fmu(" in b and "x_r" in b and "QuarterCar" in b]
    lag_free = [b for b in blocks if "FMU2Slave(" in b and "QuarterCar" in b]
    assert len(bump) == 1 and len(lag_free) == 1, "the README's bump example and its lag-free loop"
    return blocks[0], bump[0], lag_free[0]


def test_readme_bump_and_lag_free_loop_run():
    imports, bump, lag_free = readme_guidance_blocks()
    namespace: dict = {}
    cwd = os.getcwd()
    os.chdir(REPO_ROOT)
    try:
        exec(compile(imports.split("\nt = ")[0] + "\n" + bump + "\n" + lag_free, "README.md", "exec"), namespace)
    finally:
        os.chdir(cwd)
    # The README's bump is the studies' bump, and its loop reads the outputs without lag.
    x_r, v_r = studies.bump_road(namespace["t"])
    np.testing.assert_allclose(namespace["x_r"], x_r, rtol=0, atol=1e-15)
    np.testing.assert_allclose(namespace["v_r"], v_r, rtol=0, atol=1e-13)
    rows = np.array(namespace["rows"])
    assert rows[:, 1].max() == pytest.approx(studies.tire_lag(1e-3).true_peak, abs=0.5)
