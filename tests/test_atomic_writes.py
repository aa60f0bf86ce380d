"""flexmech_auto.atomic: a reader never sees half a file, and a failed write leaves the
previous version and no temporary file behind."""
import threading

import pytest

from flexmech_auto.atomic import private_suffix, write_atomic, write_text_atomic


def test_failed_write_keeps_the_previous_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "events.json"
    write_text_atomic(path, "old")

    def half(tmp):
        tmp.write_text("half of the new")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic(path, half)
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["events.json"]


def test_two_threads_of_one_process_write_through_different_temporary_names():
    names = []
    thread = threading.Thread(target=lambda: names.append(private_suffix()))
    thread.start()
    thread.join()
    assert names[0] != private_suffix()
