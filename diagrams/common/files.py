"""Writing results without ever leaving a half-written file behind."""

import json
import os
import tempfile
from pathlib import Path


def write_atomically(path, write) -> Path:
    """Calls write(tmp_path) for a temporary file beside path, then renames it onto path.

    A reader sees the old file or the new one, never a partial one, even if the run is killed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_json(path, data) -> Path:
    return write_atomically(path, lambda tmp: tmp.write_text(json.dumps(data, indent=2) + "\n"))
