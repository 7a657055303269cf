"""Landing policies: the scripted rules (:mod:`~agents.policies.scripted`), shipped
and saved SB3 agents, and the registry that makes any of them by name
(:func:`make_policy`, :mod:`~agents.policies.registry`: one table of every policy,
to which :func:`register_policy` adds one).

The registry is imported on first use, so the decision features can import the
scripted rules without a cycle.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from agents.policies.registry import (
        Policy,
        PolicyEntry,
        SB3Policy,
        make_policy,
        needs_oracle_forecast,
        policy_entries,
        policy_entry,
        policy_names,
        register_policy,
        resolve_policy_path,
        unregister_policy,
    )
    from agents.policies.trust import UntrustedFileWarning

__all__ = [
    "Policy",
    "PolicyEntry",
    "SB3Policy",
    "UntrustedFileWarning",
    "make_policy",
    "needs_oracle_forecast",
    "policy_entries",
    "policy_entry",
    "policy_names",
    "register_policy",
    "resolve_policy_path",
    "unregister_policy",
]


def __getattr__(name: str) -> Any:
    if name == "UntrustedFileWarning":
        return importlib.import_module("agents.policies.trust").UntrustedFileWarning
    if name in __all__:
        return getattr(importlib.import_module("agents.policies.registry"), name)
    raise AttributeError(f"module 'agents.policies' has no attribute {name!r}")
