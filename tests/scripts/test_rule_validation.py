"""scripts/studies/rule_validation.py: a margin sweep of the window_margin rule flies the
rule with each margin on the validation seed, and a reporting seed is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from scripts.studies import rule_validation as rv


def test_the_reporting_seeds_are_refused() -> None:
    from scripts.studies import v2_validation as v2v

    assert rv.REPORTING_SEEDS == (4099, 6151, 8513, 9371, 2719)  # every one the README names
    for seed in rv.REPORTING_SEEDS:
        with pytest.raises(ValueError, match="--seed: .* reporting seed"):
            rv.main(rv.Args(rule="window_margin", seed=seed))
        with pytest.raises(ValueError, match="--seed: .* reporting seed"):
            v2v.main(v2v.Args(seed=seed))


def test_a_window_margin_sweep_records_each_margin(tmp_path: Path) -> None:
    out = tmp_path / "sweep.json"
    args = rv.Args(
        rule="window_margin", env="ShipLanding/Timing-v2", margins_s=(0.0, 0.3),
        thresholds=(0.8,), episodes=1, workers=1, env_kwargs='{"wind": null}', json=str(out),
    )  # fmt: skip
    res = rv.main(args)
    assert list(res["summary"]) == ["margin 0 s / threshold 0.8", "margin 0.3 s / threshold 0.8"]
    assert [r["timing_margin_s"] for r in res["records"]] == [0.0, 0.3]
    assert all(r["seed"] == res["records"][0]["seed"] for r in res["records"])  # same sea
    assert out.exists() and res["provenance"]["commit"]
