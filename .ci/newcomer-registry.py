#!/usr/bin/env python3
"""Hides from cargo's registry what the README's two commands never fetch, and brings it back.

A newcomer's registry holds only what `cargo run` and `cargo test` downloaded: the crates of
the workspace's default members and their dev-dependencies. On a warm CI machine the registry
also holds what later phases fetched (clippy --workspace and maturin bring pyo3 for the
Python module), so a test that needs one of those crates would pass here and fail for the
newcomer. `hide STASH` moves every registry crate (its .crate file and unpacked source) that
no default member needs into STASH; `restore STASH` moves them back. Renames only: no build
is invalidated, since the crates left in place keep their paths.

Usage: newcomer-registry.py hide STASH | restore STASH | list (what hide would move)
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path


def cargo_home() -> Path:
    return Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo"))


def host_triple() -> str:
    out = subprocess.run(["rustc", "-vV"], capture_output=True, text=True, check=True).stdout
    return next(l.split(": ", 1)[1] for l in out.splitlines() if l.startswith("host: "))


def needed_and_all():
    """(names-versions the default members need, names-versions of the whole workspace)."""
    out = subprocess.run(
        # This machine's platform only: the resolve lists every platform's crates (Android,
        # Windows, macOS), which no build here downloads.
        ["cargo", "metadata", "--format-version", "1", "--locked", "--offline",
         "--filter-platform", host_triple()],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        # Cold: the registry lacks some crates of the workspace, so it holds nothing extra.
        return None
    meta = json.loads(out.stdout)
    packages = {p["id"]: p for p in meta["packages"]}
    nodes = {n["id"]: n for n in meta["resolve"]["nodes"]}
    default = meta.get("workspace_default_members") or meta["workspace_members"]
    seen, todo = set(), list(default)
    while todo:
        pid = todo.pop()
        if pid in seen:
            continue
        seen.add(pid)
        for dep in nodes[pid]["deps"]:
            kinds = {k["kind"] for k in dep["dep_kinds"]}
            # Dev-dependencies count for the workspace's own crates (cargo test builds them),
            # never for a dependency's.
            if kinds == {"dev"} and pid not in default:
                continue
            todo.append(dep["pkg"])

    def key(pid):
        p = packages[pid]
        return f'{p["name"]}-{p["version"]}'

    registry = [pid for pid, p in packages.items() if (p.get("source") or "").startswith("registry+")]
    return {key(p) for p in registry if p in seen}, {key(p) for p in registry}


def hide(stash: Path, dry_run: bool = False):
    sets = needed_and_all()
    if sets is None:
        print("newcomer: the registry lacks some of the workspace's crates (cold): nothing to hide")
        return
    needed, everything = sets
    extra = sorted(everything - needed)
    if dry_run:
        print("\n".join(extra))
        return
    stash.mkdir(parents=True, exist_ok=True)
    moved = 0
    for kind in ("cache", "src"):
        for registry in (cargo_home() / "registry" / kind).glob("*"):
            for name in extra:
                path = registry / (name + ".crate" if kind == "cache" else name)
                if path.exists():
                    target = stash / kind / registry.name / path.name
                    target.parent.mkdir(parents=True, exist_ok=True)
                    shutil.move(str(path), str(target))
                    moved += 1
    print(f"newcomer: {len(extra)} crates no default member needs ({', '.join(extra[:8])}"
          f"{', ...' if len(extra) > 8 else ''}) hidden from the registry ({moved} entries)")


def restore(stash: Path):
    if not stash.exists():
        return
    for kind_dir in stash.iterdir():
        for registry in kind_dir.iterdir():
            for path in registry.iterdir():
                target = cargo_home() / "registry" / kind_dir.name / registry.name / path.name
                if target.exists():
                    # The newcomer's commands fetched it again: keep theirs.
                    shutil.rmtree(path) if path.is_dir() else path.unlink()
                else:
                    shutil.move(str(path), str(target))
    shutil.rmtree(stash)


if __name__ == "__main__":
    if sys.argv[1:] == ["list"]:
        hide(Path(), dry_run=True)
    elif len(sys.argv) == 3 and sys.argv[1] in ("hide", "restore"):
        {"hide": hide, "restore": restore}[sys.argv[1]](Path(sys.argv[2]))
    else:
        sys.exit(__doc__)
