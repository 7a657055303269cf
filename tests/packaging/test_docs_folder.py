"""``docs/`` holds documentation (pages, tables, figures) and ``results/`` the data
behind it, neither training logs: the files git tracks in ``docs/`` stay under 3 MB and
include no result record (they go to ``results/``), neither folder holds a training
artefact (TensorBoard event file, model archive, pickle, torch checkpoint) and
``results/`` holds text only, and every relative link of a page in ``docs/``, of
``README.md`` or of ``scripts/README.md`` points to a tracked file or folder (into
``results/`` too)."""

from __future__ import annotations

import fnmatch
import re
import shutil
import subprocess
from functools import cache
from pathlib import Path, PurePosixPath

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS_LIMIT_BYTES = 3_000_000
ARTEFACTS = ("events.out.tfevents*", "*.zip", "*.pkl", "*.pt", "*.pth", "*.ckpt")
RECORDS = (".json", ".jsonl", ".csv")
"""Suffixes of the result records, which live in ``results/``, not in ``docs/``."""

_FENCE = re.compile(r"^(```|~~~).*?^\1", re.M | re.S)
_CODE = re.compile(r"`[^`\n]*`")
_MD_LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_HTML_LINK = re.compile(r"""\b(?:src|href)\s*=\s*["']([^"']+)["']""")


@cache
def tracked() -> tuple[str, ...]:
    """Paths git tracks in the repository (skips the test without git or a checkout)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    out = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    if out.returncode != 0:
        pytest.skip(f"not a git checkout: {out.stderr.strip()}")
    return tuple(p for p in out.stdout.split("\0") if p)


def files_under(folder: str) -> list[str]:
    """Tracked files under ``folder`` (``"docs"``, ``"results"``) that are in the checkout."""
    return [p for p in tracked() if p.startswith(folder + "/") and (ROOT / p).is_file()]


def docs_files() -> list[str]:
    return files_under("docs")


def link_targets(text: str) -> list[str]:
    """The link targets of a Markdown page, outside code blocks and code spans."""
    text = _CODE.sub("", _FENCE.sub("", text))
    return [m.group(1) for rx in (_MD_LINK, _HTML_LINK) for m in rx.finditer(text)]


def broken_links(root: Path, page: str, files: set[str]) -> list[str]:
    """Relative links of ``page`` (a path under ``root``) to none of ``files`` (paths
    under ``root``) and to no folder holding one of them."""
    folders = {str(PurePosixPath(f).parent) for f in files}
    folders |= {str(p) for f in files for p in PurePosixPath(f).parents}
    broken = []
    root = root.resolve()
    for target in link_targets((root / page).read_text(encoding="utf-8")):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I) or target.startswith(("#", "/")):
            continue  # a URL, mailto:, an anchor on the page, or a site-absolute path
        path = target.split("#", 1)[0].split("?", 1)[0]
        resolved = (root / page).parent.joinpath(path).resolve()
        try:
            rel = resolved.relative_to(root).as_posix()
        except ValueError:
            broken.append(f"{target} (outside the repository)")
            continue
        if rel not in files and rel not in folders:
            broken.append(target)
    return broken


def test_docs_stays_under_its_size_limit() -> None:
    sizes = {p: (ROOT / p).stat().st_size for p in docs_files()}
    total = sum(sizes.values())
    largest = ", ".join(f"{p} {n:,}" for p, n in sorted(sizes.items(), key=lambda x: -x[1])[:5])
    assert total < DOCS_LIMIT_BYTES, (
        f"docs/ tracks {total:,} bytes (limit {DOCS_LIMIT_BYTES:,}); largest: {largest}"
    )


def test_result_records_live_in_results_not_docs() -> None:
    found = [p for p in docs_files() if p.endswith(RECORDS)]
    assert not found, (
        f"result records in docs/ (write them to the same sub-path under results/, "
        f"and link them from the page): {found}"
    )


@pytest.mark.parametrize("folder", ["docs", "results"])
def test_no_training_artefacts(folder: str) -> None:
    found = [
        p for p in files_under(folder) if any(fnmatch.fnmatch(Path(p).name, a) for a in ARTEFACTS)
    ]
    assert not found, (
        f"training artefacts in {folder}/ (write them to the run's --out folder; "
        f"shipped agents go to assets/): {found}"
    )


def test_results_holds_text_only() -> None:
    files = files_under("results")
    assert files, "results/ (the data behind docs/) is missing"
    binary = []
    for p in files:
        data = (ROOT / p).read_bytes()
        try:
            data.decode("utf-8")
        except UnicodeDecodeError:
            binary.append(p)
            continue
        if b"\0" in data:
            binary.append(p)
    assert not binary, f"binary files in results/ (records are JSON, JSONL, CSV or text): {binary}"


def test_relative_links_of_docs_and_readme_resolve() -> None:
    files = set(tracked())
    pages = [p for p in docs_files() if p.endswith(".md")]
    assert "docs/README.md" in pages, "docs/README.md (the index of docs/) is missing"
    broken = {
        page: bad
        for page in ["README.md", "scripts/README.md", *pages]
        if (bad := broken_links(ROOT, page, files))
    }
    assert not broken, f"links to files that do not exist: {broken}"


def test_the_link_check_finds_broken_markdown_and_html_links(tmp_path: Path) -> None:
    text = (
        "[ok](img/p.png) ![fig](img/missing.png) [up](../README.md#top) [dir](img/)\n"
        '<img src="img/p.png" width="49%"> <a href="gone.md">x</a> [web](https://x.org/a)\n'
        "[far](../../elsewhere.md) `[code](nothing.md)`\n```\n[fenced](nothing.md)\n```\n"
        "[data](../results/eval/r.json) [runs](../results/eval/) [old](eval/r.json)\n"
    )
    (tmp_path / "docs" / "img").mkdir(parents=True)
    (tmp_path / "docs" / "a.md").write_text(text)
    files = {"docs/a.md", "docs/img/p.png", "README.md", "results/eval/r.json"}
    assert "nothing.md" not in " ".join(link_targets(text))  # code is not a link
    assert broken_links(tmp_path, "docs/a.md", files) == [
        "img/missing.png", "../../elsewhere.md (outside the repository)", "eval/r.json", "gone.md",
    ]  # fmt: skip
