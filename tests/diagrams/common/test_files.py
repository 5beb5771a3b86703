"""Result files: their mode follows the umask, and unwritable paths are refused before any work."""

import os
import stat

import pytest

from hapticsim.diagrams.common.files import check_writable_dir, check_writable_file, write_json


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_written_files_get_the_mode_the_umask_gives(tmp_path, umask):
    old = os.umask(umask)
    try:
        path = write_json(tmp_path / "sub" / "result.json", {"a": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_a_writable_directory_passes_and_nothing_is_created(tmp_path):
    target = tmp_path / "a" / "b"
    assert check_writable_dir(target) == target
    assert list(tmp_path.iterdir()) == []


def test_a_directory_under_proc_is_refused_naming_it():
    with pytest.raises(ValueError, match="/proc/x"):
        check_writable_dir("/proc/x")


def test_an_existing_file_is_not_a_directory(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match="is an existing file"):
        check_writable_dir(tmp_path / "f")
    with pytest.raises(ValueError, match="is a file"):
        check_writable_dir(tmp_path / "f" / "below")


def test_a_file_path_that_is_a_directory_is_refused(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        check_writable_file(tmp_path)


def test_a_file_under_proc_is_refused_naming_it():
    with pytest.raises(ValueError, match="/proc/f.json"):
        check_writable_file("/proc/f.json")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_a_read_only_directory_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        with pytest.raises(ValueError, match="no permission"):
            check_writable_file(locked / "x.json")
    finally:
        locked.chmod(0o700)
