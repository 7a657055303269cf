"""Reproducible experiments (paper reproduction, forecaster training, benchmarks).

Each script has a ``@dataclass Args`` and ``main(args) -> results`` so tests can
run it at tiny budgets; run them as ``python -m scripts.<name> --help``."""
