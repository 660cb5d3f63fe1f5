"""Where the bench scripts find the fusemap binary: the workspace's release build unless
--bin names another, always made absolute (the scripts run their cases in their own folders)."""

import sys
from pathlib import Path

DEFAULT = str(Path(__file__).resolve().parent.parent / "target" / "release" / "fusemap")


def executable(path: str) -> Path:
    """The fusemap binary at `path`, absolute; exits naming `path` when there is none."""
    b = Path(path).resolve()
    if not b.is_file():
        sys.exit(f"{path}: no fusemap binary there (cargo build --release -p fusemap-cli)")
    return b
