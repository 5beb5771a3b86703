"""Writing results without ever leaving a half-written file behind, and checking before a long run that
they can be written at all."""

import json
import os
import tempfile
from pathlib import Path


def _umask() -> int:
    # The process's umask can only be read by setting it; set it back at once.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_atomically(path, write) -> Path:
    """Calls write(tmp_path) for a temporary file beside path, then renames it onto path.

    A reader sees the old file or the new one, never a partial one, even if the run is killed. The file
    gets the mode an ordinary open() would give it (0666 less the umask): mkstemp makes it private
    (0600), which would keep a report directory from being served or shared.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    try:
        os.fchmod(fd, 0o666 & ~_umask())
    finally:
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


def _why_not_writable(directory: Path) -> str | None:
    """Why no file could be made in directory (made first if missing), or None if one can."""
    existing = directory
    while not existing.exists() and existing.parent != existing:
        existing = existing.parent
    if not existing.is_dir():
        return f"{existing} is a file"
    if not os.access(existing, os.W_OK | os.X_OK):
        return f"no permission to write in {existing}"
    # Some file systems (/proc, /sys) grant write permission and still refuse every new file: try one.
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".hapticsim-check.")
    except OSError as error:
        return f"{existing} accepts no new file ({error.strerror or error})"
    os.close(fd)
    os.unlink(probe)
    return None


def check_writable_dir(path, what: str = "output directory") -> Path:
    """Refuses (ValueError naming the path and the reason) a directory that cannot be made or written.

    Leaves nothing behind: the nearest existing ancestor must be a directory in which a file can be
    made, so that the run can create the rest when it writes its first file.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{what} {path} is an existing file, not a directory")
    reason = _why_not_writable(path)
    if reason:
        raise ValueError(f"{what} {path} cannot be written: {reason}")
    return path


def check_writable_file(path, what: str = "output file") -> Path:
    """Refuses (ValueError naming the path and the reason) a file path that cannot be written."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{what} {path} is a directory")
    reason = _why_not_writable(path.parent)
    if reason:
        raise ValueError(f"{what} {path} cannot be written: {reason}")
    return path
