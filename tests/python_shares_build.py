"""The Python module shares `cargo build`'s artifacts: every crate that both the binary
(`dynasim`) and the module (`dynasim-python`) compile for the target gets the same features in
both, so `maturin develop` after `cargo build` compiles only PyO3 and the module's own crate.
The binary's window (winit, egui) turns on features of shared crates that the module alone would
not; the module's feature pins in app/python/Cargo.toml name them. This names any crate whose
features differ, with the pin to add. (Host units, build scripts and proc macros, are left out:
PyO3's own macro chain adds some that the binary never builds.)

    python3 tests/python_shares_build.py      # tests/python.sh runs it first
"""

import collections
import os
import subprocess
import sys


def features(package):
    cargo = os.environ.get("CARGO", "cargo")
    out = subprocess.run(
        [cargo, "tree", "--offline", "-p", package, "--prefix", "none",
         "-e", "normal,no-proc-macro", "-f", "{p}|{f}"],
        capture_output=True, text=True, check=True,
    ).stdout
    found = collections.defaultdict(set)
    for line in out.splitlines():
        line = line.removesuffix(" (*)")
        if "|" in line:
            name, feats = line.split("|", 1)
            found[" ".join(name.split(" ")[:2])].add(feats)
    return found


def main():
    binary, module = features("dynasim"), features("dynasim-python")
    if len(binary) < 100:
        sys.exit(f"python_shares_build: cargo tree listed only {len(binary)} crates")
    differ = [
        f"{p}: binary {sorted(binary[p])}, module {sorted(module[p])}"
        for p in sorted(module)
        if p in binary and module[p] != binary[p]
    ]
    if differ:
        sys.exit(
            "these crates would be compiled again for the Python module; pin the binary's "
            "features on app/python/Cargo.toml's dependencies:\n" + "\n".join(differ)
        )
    shared = sum(1 for p in module if p in binary)
    print(f"python_shares_build: {shared} crates shared with the binary, same features")


if __name__ == "__main__":
    main()
