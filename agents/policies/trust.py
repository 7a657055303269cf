"""The trust boundary of saved-agent files: what loading one may do, and its limits.

A saved SB3 agent is code as much as data: Stable-Baselines3 unpickles (with
cloudpickle) entries of the model zip's own ``data`` file even when the agent has
no ``.pkl`` beside it, and the VecNormalize statistics (``vecnormalize.pkl``) are
a pickle. Unpickling can run any code. So:

* the files shipped in the package's ``assets`` folder load silently;
* any other zip or pickle is loaded after one line, an
  :class:`UntrustedFileWarning`, saying that it can run code. Give
  ``trusted=True`` to the loader (:func:`~agents.policies.registry.make_policy`,
  :class:`~agents.policies.sb3.SB3Policy`,
  :class:`~agents.policies.ensemble.EnsemblePolicy`) or ``--trust-agent-files``
  to ``ship-landing`` to silence it (the flag sets :data:`TRUST_ENV` for the
  command and its worker processes). The warning is given once per file and
  process tree: a worker process started after its parent warned about a file
  does not repeat it (the warned files are listed in :data:`WARNED_ENV`);
* an ensemble manifest names its members by paths relative to its own folder
  (no absolute path, no ``..``) or by shipped names, at most
  :data:`ENSEMBLE_MEMBERS_MAX` of them (:mod:`agents.policies.ensemble`);
* a model zip may inflate to at most :data:`ZIP_INFLATED_MAX_BYTES`, checked
  from its directory before anything is unpacked (:func:`check_zip`).

Every refusal is a ``ValueError`` naming the file, what is wrong and the limit,
which ``ship-landing`` prints in one line before exiting with status 2.
"""

from __future__ import annotations

import os
import pickle
import warnings
import zipfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = [
    "ENSEMBLE_MEMBERS_MAX",
    "TRUST_ENV",
    "WARNED_ENV",
    "ZIP_INFLATED_MAX_BYTES",
    "UntrustedFileWarning",
    "check_zip",
    "is_shipped",
    "load_pickle",
    "warn_untrusted",
]

ENSEMBLE_MEMBERS_MAX = 64
"""Most members an ensemble manifest may list (each one is a model in memory)."""
ZIP_INFLATED_MAX_BYTES = 256 * 2**20
"""Largest total size (bytes) the entries of a model zip may inflate to: 256 MiB.
The shipped agents inflate to about 1 MB each."""
TRUST_ENV = "SHIP_LANDING_TRUST_AGENT_FILES"
"""Environment variable: ``1`` trusts every agent file (no
:class:`UntrustedFileWarning`), as ``trusted=True`` does; ``ship-landing
--trust-agent-files`` sets it for the command and its workers."""
WARNED_ENV = "SHIP_LANDING_WARNED_AGENT_FILES"
"""Environment variable the warning keeps the files it was given for (joined by
``os.pathsep``), so that worker processes, which inherit it, do not repeat it."""


class UntrustedFileWarning(UserWarning):
    """A saved-agent file that is not shipped with the package is being loaded:
    unpickling it can run code (see the module docstring)."""


def _assets_root() -> Path:
    import assets

    return Path(assets.ASSETS_DIR).resolve()


def is_shipped(path: Path | str) -> bool:
    """Whether ``path`` (symbolic links followed) is a file of the package's ``assets``."""
    try:
        Path(path).resolve().relative_to(_assets_root())
    except ValueError:
        return False
    return True


def _trusted_by_environment() -> bool:
    return os.environ.get(TRUST_ENV, "").strip().lower() in ("1", "true", "yes")


def warn_untrusted(paths: Iterable[Path | str], trusted: bool = False) -> None:
    """One :class:`UntrustedFileWarning` line for the ``paths`` about to be loaded
    (a model zip and its statistics) that are not shipped, unless ``trusted``,
    :data:`TRUST_ENV` is set, or this process (or its parent) warned about them."""
    if trusted or _trusted_by_environment():
        return
    warned = [w for w in os.environ.get(WARNED_ENV, "").split(os.pathsep) if w]
    new = [str(Path(p).resolve()) for p in paths if not is_shipped(p)]
    new = [p for p in dict.fromkeys(new) if p not in warned]
    if not new:
        return
    os.environ[WARNED_ENV] = os.pathsep.join([*warned, *new])
    files = " and ".join(new)
    warnings.warn(
        f"loading {files}: not shipped with the package, and unpickling can run code; load "
        "only agents you trust (trusted=True or ship-landing --trust-agent-files silences "
        "this)",
        UntrustedFileWarning,
        stacklevel=3,
    )


def check_zip(path: Path) -> None:
    """Check, from its directory and before anything is unpacked, that ``path`` is
    a zip archive whose entries inflate to at most :data:`ZIP_INFLATED_MAX_BYTES`;
    ``ValueError`` naming the file, the limit and the measured size otherwise."""
    try:
        with zipfile.ZipFile(path) as zf:
            total = sum(info.file_size for info in zf.infolist())
    except IsADirectoryError:
        raise ValueError(f"policy {path}: is a folder, not an SB3 model zip") from None
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError) as err:
        raise ValueError(f"policy {path}: not a zip archive, so not an SB3 model ({err})") from None
    except OSError as err:
        raise ValueError(f"policy {path}: cannot read it ({err.strerror or err})") from None
    if total > ZIP_INFLATED_MAX_BYTES:
        raise ValueError(
            f"policy {path}: its entries inflate to {total} bytes, more than the limit of "
            f"{ZIP_INFLATED_MAX_BYTES} bytes ({ZIP_INFLATED_MAX_BYTES // 2**20} MiB) for a "
            "saved agent"
        )


def load_pickle(path: Path, what: str = "VecNormalize statistics") -> Any:
    """The object pickled in ``path``; ``ValueError`` naming the file for a folder,
    an unreadable file or a damaged pickle (whatever unpickling raised)."""
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except IsADirectoryError:
        raise ValueError(f"policy: {path} is a folder, not the pickled {what}") from None
    except OSError as err:
        raise ValueError(f"policy: cannot read {path} ({err.strerror or err})") from None
    except Exception as err:  # UnpicklingError, EOFError, ImportError, AttributeError, ...
        raise ValueError(
            f"policy: {path} is not readable {what} (a damaged pickle: {type(err).__name__}: {err})"
        ) from None
