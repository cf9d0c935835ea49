"""The experiment scripts' documents: the failure effects carry a bootstrap interval, and
``--tables-only`` regenerates Tables 1 and 2 while keeping the profile and failures sections."""

from __future__ import annotations

from pathlib import Path

from server.benchmarks import experiment
from server.benchmarks.failure_experiment import END, START, _effect


def _interval(text: str) -> tuple[float, float, float]:
    effect, _, rest = text.partition(" [")
    low, _, high = rest.rstrip("]").partition(", ")
    return float(effect), float(low), float(high)


def test_the_effect_is_the_difference_of_means_inside_its_interval() -> None:
    effect, low, high = _interval(_effect([3.0, 4.0, 5.0, 4.0] * 5, [20.0, 22.0, 21.0, 19.0] * 5))
    assert effect == -16.5
    assert low < effect < high < 0.0  # a clear effect: the interval excludes no difference
    effect, low, high = _interval(_effect([1.0, 0.0, 2.0, 1.0] * 5, [0.0, 2.0, 1.0, 1.0] * 5))
    assert effect == 0.0 and low < 0.0 < high


def test_tables_only_keeps_the_profile_and_failures_sections(tmp_path: Path) -> None:
    out = tmp_path / "experiments.md"
    profiles = f"{experiment.PROFILES_HEADING}: kept as it was\n\n| a | b |\n"
    failures = f"{START}\n## Failures: kept too\n{END}\n"
    out.write_text(f"# old tables\n\nold numbers\n\n{profiles}\n{failures}", encoding="utf-8")
    quick = "--sessions 1 --minutes 0.02 --workers 1 --evidence-sessions 1 --evidence-minutes 0.02"
    code = experiment.main([*quick.split(), "--variant-sessions", "1", "--tables-only",
                            "--output", str(out)])  # fmt: skip
    assert code == 0
    text = out.read_text(encoding="utf-8")
    assert "old numbers" not in text
    assert "## Tables 1 and 2" in text
    assert text.count(experiment.PROFILES_HEADING) == 1 and profiles in text
    assert text.count(START) == 1 and failures.strip() in text
