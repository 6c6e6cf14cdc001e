"""Human labels of the internal names trends and reports show (tests, configurations, methods, step flags)."""

from __future__ import annotations

TEST_LABELS = {
    "straight_walk": "straight walk",
    "timed_up_and_go": "timed up and go",
    "free_walk": "free walk",
}

METHOD_LABELS = {
    "best": "default method",
    "paper": "paper's method (published reference)",
    "complementary": "complementary filter",
    "gyro": "gyroscope integration",
}

FLAG_LABELS = {
    "turning": "turning",
    "not_converged": "angle estimate not settled",
    "clipped": "sensor saturated",
    "gyro_clipped": "gyroscope saturated",
    "implausible_length": "implausible length",
    "irregular": "irregular timing",
    "stumble": "stumble",
    "bout_start": "first step of a walk",
    "weak_anchor": "no standing start",
    "backward": "backward step",
    "unsynchronised": "sensors without a common clock (no left/right split)",
}


def test_label(test: str) -> str:
    return TEST_LABELS.get(test, test.replace("_", " "))


def method_label(method: str) -> str:
    return METHOD_LABELS.get(method, method.replace("_", " "))


def flag_label(flag: str) -> str:
    return FLAG_LABELS.get(flag, flag.replace("_", " "))


def config_label(sensors: int, thigh: str | None, method: str) -> str:
    """``4 sensors · best`` as a clinician reads it: "4 sensors (shanks and thighs), default method"."""
    where = {4: "shanks and thighs", 2: "shanks"}.get(sensors, f"shanks and {thigh or 'one'} thigh")
    return f"{sensors} sensors ({where}), {method_label(method)}"


def condition_label(condition: str | None) -> str:
    return condition.strip() if condition and condition.strip() else "condition not recorded"
