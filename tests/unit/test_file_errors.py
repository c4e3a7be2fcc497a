"""File-system errors and path messages (bad-input audit, issue 21): an ``OSError`` of a user's
file (a full disk, a file larger than ``ulimit -f``, a name longer than the file system allows)
is one ``error:`` line naming the path and the OS's reason, exit 2, the old file kept and no
temporary file left; a path says what it really is (a directory, a FIFO, an empty name, a
dangling symbolic link); an existing path of any kind needs ``--force``."""

import errno
import os
import subprocess
import sys
import textwrap

import pytest

from exudyn_gearbox import cli
from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.files import check_output_file, write_atomically, write_text_atomically

LONG = "a" * 300  # longer than the 255 bytes of a name on common file systems


def _one_line_error(capsys, argv, *needles):
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in captured.err, captured.err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


# --- OSError from writing ------------------------------------------------------------------
def test_a_full_disk_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    old = tmp_path / "run.npz"
    old.write_bytes(b"old")

    def write(fh):
        fh.write(b"partial")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(GearboxError) as info:
        write_atomically(old, write, force=True)
    assert "'" + str(old) + "'" in str(info.value) and "No space left on device" in str(info.value)
    assert old.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]


def test_a_file_larger_than_ulimit_f_is_one_message(tmp_path):
    """RLIMIT_FSIZE in a subprocess: Python ignores SIGXFSZ, so the write fails with EFBIG."""
    script = textwrap.dedent(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
        from exudyn_gearbox.errors import GearboxError
        from exudyn_gearbox.files import write_text_atomically
        try:
            write_text_atomically({str(tmp_path / 'big.csv')!r}, "x" * 100000)
        except GearboxError as exc:
            print(exc)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr  # not killed by SIGXFSZ
    assert "big.csv" in proc.stdout and "File too large" in proc.stdout and "ulimit -f" in proc.stdout
    assert list(tmp_path.iterdir()) == []


def test_an_oserror_reaching_the_cli_is_one_line(monkeypatch, capsys):
    def fail(args):
        raise OSError(errno.EFBIG, os.strerror(errno.EFBIG), "/data/k.csv")

    monkeypatch.setattr(cli, "cmd_info", fail)
    _one_line_error(capsys, ["info"], "'/data/k.csv'", "File too large")


def test_a_name_near_the_limit_is_written(tmp_path):
    """The temporary name beside it is shorter than the name itself."""
    path = write_text_atomically(tmp_path / ("b" * 250 + ".csv"), "x")
    assert path.read_text() == "x" and [p.name for p in tmp_path.iterdir()] == [path.name]


def test_names_longer_than_the_file_system_allows(tmp_path, capsys):
    _one_line_error(capsys, ["simulate", "--t-end", "0.001", "--quiet", "--out", str(tmp_path / f"{LONG}.npz")],
                    "--out", "File name too long")
    _one_line_error(capsys, ["info", "--params", str(tmp_path / f"{LONG}.toml")], "parameter file",
                    "File name too long")
    assert list(tmp_path.iterdir()) == []


# --- what a path is ------------------------------------------------------------------------
def test_paths_say_what_they_are(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    os.mkdir("folder.npz")
    os.mkfifo("pipe.toml")
    os.mkfifo("pipe.npz")
    _one_line_error(capsys, ["analyze", "folder.npz"], "'folder.npz' is a directory")
    _one_line_error(capsys, ["analyze", "pipe.npz"], "'pipe.npz' is a FIFO")
    _one_line_error(capsys, ["info", "--params", "pipe.toml"], "'pipe.toml' is a FIFO")
    line = _one_line_error(capsys, ["info", "--params", ""], "--params ''")
    assert "directory" not in line
    _one_line_error(capsys, ["info", "--params", "folder.toml"], "'folder.toml' not found")


def test_a_dangling_symlink_needs_force(tmp_path):
    link = tmp_path / "dangling.npz"
    link.symlink_to(tmp_path / "nowhere.npz")
    with pytest.raises(GearboxError, match="exists .a dangling symbolic link.*--force"):
        check_output_file(link, False, (".npz",))
    with pytest.raises(GearboxError, match="exists; add --force"):
        write_text_atomically(link, "new")
    assert link.is_symlink() and not (tmp_path / "nowhere.npz").exists()
    write_text_atomically(check_output_file(link, True, (".npz",)), "new", force=True)
    assert not link.is_symlink() and link.read_text() == "new"  # the link is replaced, nothing else


def test_a_fifo_is_no_output_file(tmp_path):
    pipe = tmp_path / "p.csv"
    os.mkfifo(pipe)
    with pytest.raises(GearboxError, match="is a FIFO"):
        check_output_file(pipe, True, (".csv",))


def test_a_dangling_symlink_is_no_output_folder(tmp_path):
    from exudyn_gearbox.files import check_output_folder

    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere")
    with pytest.raises(GearboxError, match="exists and is not a folder .a dangling symbolic link"):
        check_output_folder(link, True)
