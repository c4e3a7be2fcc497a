"""Bad inputs to ``exudyn-gearbox sweep`` (audit of 2026-12-23, issue 21 item 5): the case count
bounded before anything is materialised, ``--resume`` over a damaged journal or a deleted
store, a folder in use by another sweep, a scheduler address that is malformed or where no
Dask scheduler answers (only 127.0.0.1, every wait bounded), and backend/method combinations
and advice in the spec's own keys.
"""

import json
import socket
import threading
import time

import numpy as np
import pytest

from exudyn_gearbox.errors import GearboxError, ParameterError
from exudyn_gearbox.sweep import axes as axes_module
from exudyn_gearbox.sweep import spec as spec_module
from exudyn_gearbox.sweep.dataset import JOURNAL, MANIFEST, STORE, DatasetWriter, drop_partial_line, read_journal
from exudyn_gearbox.sweep.spec import spec_advice, spec_from_dict

OUTPUTS = {"channels": ["a_r1"], "sample_rate": 20000.0, "transient": 0.01, "features": ["rms"]}
SPEC_TOML = """
[set]
"solver.t_end" = 0.05
[axes]
"operating.input_speed" = [30.0, 40.0]
[outputs]
channels = ["a_r1"]
sample_rate = 20000.0
transient = 0.01
features = ["rms"]
"""


def _spec(axes, **top):
    raw = {"set": {"solver.t_end": 0.05}, "axes": axes, "outputs": OUTPUTS} | top
    return spec_from_dict(raw)


# --- 1. the case count, bounded before anything is materialised -----------------------------

def test_a_huge_range_is_refused_with_its_count_before_it_is_materialised():
    """num = 10000000000 tried to allocate 74.5 GiB (numpy.linspace): now refused at once."""
    with pytest.raises(ParameterError, match=r"\[axes\] give 10,000,000,000 cases .*at most 100,000"):
        _spec({"operating.input_speed": {"start": 30.0, "stop": 60.0, "num": 10_000_000_000}})
    with pytest.raises(ParameterError, match=r"give 1.00e18 cases"):  # a step range: counted, not built
        _spec({"operating.input_speed": {"start": 0.0, "stop": 1e6, "step": 1e-12}})


def test_the_product_of_the_axes_is_bounded(monkeypatch):
    monkeypatch.setattr(spec_module, "MAX_CASES", 12)
    axes = {"operating.input_speed": [30.0, 40.0, 50.0], "operating.load_torque": [20.0, 25.0, 30.0, 35.0]}
    assert len(_spec(axes).cases) == 12  # at the limit: runs
    axes["bearings.1.radial_clearance"] = [1e-5, 2e-5]
    with pytest.raises(ParameterError) as err:
        _spec(axes)
    assert "24 cases (product of operating.input_speed: 3 x operating.load_torque: 4 x " \
           "bearings.1.radial_clearance: 2)" in str(err.value) and "at most 12" in str(err.value)
    random = {"operating.input_speed": [30.0, 40.0, 50.0, 60.0],
              "operating.load_torque": {"distribution": "uniform", "low": 20.0, "high": 40.0, "n": 4}}
    with pytest.raises(ParameterError, match="give 16 cases"):  # 4 x the same 4 samples
        _spec(random, seed=1)


@pytest.mark.parametrize("table", [{"start": 30.0, "stop": 30.9, "step": 0.3},
                                   {"start": 30.0, "stop": 31.0, "step": 0.3},
                                   {"start": 60.0, "stop": 30.0, "step": -7.0},
                                   {"start": 1.0, "stop": 2.0, "num": 7}])
def test_an_axis_length_counted_from_its_table_equals_its_values(table):
    assert axes_module.axis_length("x", table) == len(axes_module.range_values("x", table))


def test_validation_reports_progress_and_cases_hold_only_their_values(monkeypatch):
    monkeypatch.setattr(spec_module, "PROGRESS_EVERY", 2)
    calls = []
    spec = spec_from_dict({"set": {"solver.t_end": 0.05}, "axes": {"operating.input_speed": [30.0, 35.0, 40.0]},
                           "outputs": OUTPUTS}, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(2, 3), (3, 3)]
    # one parameter set shared by all cases (15 kB each would be 1.5 GB at MAX_CASES)
    assert set(vars(spec.cases[1])) == {"case_id", "values", "base"} and spec.cases[1].base is spec.cases[0].base
    assert spec.cases[1].params.operating.input_speed == 35.0  # built on demand


# --- 2. --resume over a damaged journal or a deleted store ----------------------------------

def test_a_corrupt_journal_line_is_skipped_with_a_warning_naming_file_and_line(tmp_path):
    path = tmp_path / JOURNAL
    good = {"case_id": 0, "status": "complete", "features": {}}
    path.write_text(json.dumps(good) + "\n" + '{"case_id": 1, "sta#garbage\n' + '[1, 2]\n'
                    + json.dumps(good | {"case_id": 9}) + "\n" + '{"case_id": 1, "status": "comp')
    seen = []
    entries = read_journal(path, n_cases=4, warn=seen.append)
    assert list(entries) == [0]
    assert len(seen) == 3 and all(repr(str(path)) in w for w in seen)  # the cut-short last line: silent
    assert [w.split(" line ")[1].split()[0] for w in seen] == ["2", "3", "4"]


@pytest.mark.parametrize("text, kept", [("a\nb", "a\n"), ("a\n", "a\n"), ("", ""), ("abc", ""),
                                        ("x" * 5000 + "\n" + "y" * 5000, "x" * 5000 + "\n")])
def test_a_cut_short_last_journal_line_is_cut_off_before_appending(tmp_path, text, kept):
    """Without this the next entry is glued to the fragment: one unreadable line, that entry lost."""
    path = tmp_path / JOURNAL
    path.write_text(text)
    drop_partial_line(path)
    assert path.read_text() == kept


@pytest.fixture(scope="module")
def small_spec():
    return spec_from_dict({"set": {"solver.t_end": 0.05}, "combine": "zip",
                           "axes": {"operating.input_speed": [30.0, 40.0, 50.0]}, "outputs": OUTPUTS})


def _fake_run(n_time: int = 801) -> dict:
    return {"time": np.linspace(0.0, 0.05, n_time), "channels": {"a_r1": np.ones(n_time)},
            "metadata": {"channels": {"a_r1": {"unit": "m/s^2"}}}, "parameter_hash": "x", "wall_time_s": 1.0,
            "worker": "w"}


def _complete_folder(out, spec):
    writer = DatasetWriter(out, spec)
    for case in spec.cases:
        writer.record_complete(case, _fake_run(), {"a_r1:rms": 1.0})
    writer.close()


def test_resume_checks_the_store_against_the_journal(tmp_path, small_spec):
    """After the store was deleted, --resume said "3 of 3 complete" with NaN waveforms."""
    import shutil

    out = tmp_path / "out"
    _complete_folder(out, small_spec)
    seen = []
    writer = DatasetWriter(out, small_spec, resume=True, warn=seen.append)
    assert writer.pending() == [] and seen == []
    writer.close()
    (out / STORE / "a_r1" / "c" / "1" / "0").unlink()  # case 1's chunk of channel a_r1
    writer = DatasetWriter(out, small_spec, resume=True, warn=seen.append)
    assert [c.case_id for c in writer.pending()] == [1]
    assert "1 of the 3 cases journalled complete" in seen[0] and "case 1" in seen[0]
    writer.close()
    shutil.rmtree(out / STORE)
    seen.clear()
    writer = DatasetWriter(out, small_spec, resume=True, warn=seen.append)
    assert [c.case_id for c in writer.pending()] == [0, 1, 2] and f"{STORE} is missing" in seen[0]
    writer.close()
    assert json.loads((out / MANIFEST).read_text())["counts"]["pending"] == 3


def test_resume_over_a_corrupt_journal_line_reruns_that_case(tmp_path, small_spec):
    out = tmp_path / "out"
    _complete_folder(out, small_spec)
    lines = (out / JOURNAL).read_text().splitlines(keepends=True)
    (out / JOURNAL).write_text(lines[0] + lines[1][:30] + "\n" + lines[2] + lines[0][:20])
    seen = []
    writer = DatasetWriter(out, small_spec, resume=True, warn=seen.append)
    assert [c.case_id for c in writer.pending()] == [1] and "line 2" in seen[0]
    writer.record_complete(small_spec.cases[1], _fake_run(), {"a_r1:rms": 2.0})
    writer.close()
    assert read_journal(out / JOURNAL, 3, warn=seen.append)[1]["features"] == {"a_r1:rms": 2.0}


# --- 3. a folder in use by a running sweep ---------------------------------------------------

def test_a_folder_in_use_is_refused_and_nothing_it_holds_is_rewritten(tmp_path, small_spec, run_cli):
    out = tmp_path / "out"
    running = DatasetWriter(out, small_spec)
    running.record_complete(small_spec.cases[0], _fake_run(), {"a_r1:rms": 1.0})
    running.flush()
    before = {name: (out / name).read_bytes() for name in (MANIFEST, "features.csv", JOURNAL)}
    with pytest.raises(GearboxError, match=r"is in use by another sweep \(pid \d+\)"):
        DatasetWriter(out, small_spec, resume=True)
    with pytest.raises(GearboxError, match="exists: add --resume"):
        DatasetWriter(out, small_spec)
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC_TOML)
    refused = run_cli("sweep", spec_path, "--out", out, "--resume", "--workers", "1")
    assert refused.returncode == 2 and "in use by another sweep" in refused.stderr
    assert refused.stderr.count("\n") == 1
    assert {name: (out / name).read_bytes() for name in before} == before
    running.close()
    resumed = DatasetWriter(out, small_spec, resume=True)  # released at close
    assert [c.case_id for c in resumed.pending()] == [1, 2]
    resumed.close()


def test_a_sweep_that_fails_before_its_first_case_leaves_no_folder(tmp_path, small_spec, monkeypatch):
    from exudyn_gearbox.sweep import engine

    def fail(*args, **kwargs):
        raise GearboxError("cannot start")

    monkeypatch.setattr(engine, "warm_cache", fail)
    with pytest.raises(GearboxError, match="cannot start"):
        engine.run_sweep(small_spec, tmp_path / "new", workers=1)
    assert not (tmp_path / "new").exists()
    out = tmp_path / "out"  # a folder with a recorded case, resumed: kept as it was
    writer = DatasetWriter(out, small_spec)
    writer.record_complete(small_spec.cases[0], _fake_run(), {"a_r1:rms": 1.0})
    writer.close(failed=True)
    assert (out / JOURNAL).read_text().count("\n") == 1
    with pytest.raises(GearboxError, match="cannot start"):
        engine.run_sweep(small_spec, out, workers=1, resume=True)
    assert (out / JOURNAL).read_text().count("\n") == 1 and (out / STORE).is_dir()


# --- 4. the scheduler ------------------------------------------------------------------------

@pytest.mark.parametrize("address", ["notaurl", "tcp://127.0.0.1", "tcp://127.0.0.1:0", "tcp://127.0.0.1:99999",
                                     "http://127.0.0.1:8786", "", "tcp://:8786", "tcp://a b:8786"])
def test_a_malformed_scheduler_address_is_refused(address):
    from exudyn_gearbox.sweep.engine import check_scheduler_address

    with pytest.raises(GearboxError, match=r"--scheduler .*not a scheduler address.*tcp://127.0.0.1:8786"):
        check_scheduler_address(address)


def test_scheduler_addresses_that_parse():
    from exudyn_gearbox.sweep.engine import check_scheduler_address

    assert check_scheduler_address("tcp://10.0.0.1:8786") == ("tcp", "10.0.0.1", 8786)
    assert check_scheduler_address("head-node.cluster:8786") == ("tcp", "head-node.cluster", 8786)
    assert check_scheduler_address("tls://[::1]:8786") == ("tls", "::1", 8786)


def test_the_scheduler_address_is_checked_before_the_spec(run_cli, tmp_path):
    result = run_cli("sweep", tmp_path / "missing.toml", "--out", tmp_path / "out", "--scheduler", "notaurl")
    assert result.returncode == 2 and result.stderr.startswith("error: --scheduler 'notaurl': not a")
    assert result.stderr.count("\n") == 1 and not (tmp_path / "out").exists()


class _Server:
    """A TCP server on 127.0.0.1 in a thread: ``reply`` bytes to every connection (None: reads
    and never answers, as a plain HTTP server does to Dask's handshake)."""

    def __init__(self, reply: bytes | None):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.reply, self.stop, self.conns = reply, threading.Event(), []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"

    def _serve(self):
        while not self.stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.conns.append(conn)
            if self.reply is not None:
                conn.sendall(self.reply)

    def close(self):
        self.stop.set()
        self.thread.join(timeout=5)
        for c in self.conns:
            c.close()
        self.sock.close()


@pytest.fixture
def server(request):
    srv = _Server(request.param)
    yield srv
    srv.close()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_no_scheduler_listening_is_said_at_once():
    from exudyn_gearbox.sweep.engine import connect_scheduler

    start = time.monotonic()
    with pytest.raises(GearboxError, match=r"cannot connect to 127.0.0.1:\d+ \(Connection refused\)"):
        connect_scheduler(f"tcp://127.0.0.1:{_free_port()}", timeout=2.0)
    assert time.monotonic() - start < 2.0


@pytest.mark.parametrize("server", [b"\xff" * 64, b"HTTP/1.0 400 Bad Request\r\n\r\n" + b"\x00" * 64], indirect=True)
def test_a_server_answering_garbage_is_no_scheduler(server):
    """It made Dask try to allocate 3 EiB (a frame length read from the garbage)."""
    from exudyn_gearbox.sweep.engine import connect_scheduler

    with pytest.raises(GearboxError, match="answers, but not as a Dask scheduler"):
        connect_scheduler(server.address, timeout=2.0)


@pytest.mark.parametrize("server", [None], indirect=True)
def test_a_server_that_never_answers_is_refused_within_the_timeout(server):
    """A plain HTTP server waits for a request line that Dask never sends: Dask's own connect hung."""
    from exudyn_gearbox.sweep.engine import connect_scheduler

    start = time.monotonic()
    with pytest.raises(GearboxError, match="gives no Dask answer within 1 s"):
        connect_scheduler(server.address, timeout=1.0)
    assert time.monotonic() - start < 6.0


@pytest.mark.parametrize("server", [b"\xff" * 64], indirect=True)
def test_a_sweep_that_cannot_reach_its_scheduler_leaves_no_folder(server, small_spec, tmp_path):
    from exudyn_gearbox.sweep.engine import run_sweep

    with pytest.raises(GearboxError, match="--scheduler"):
        run_sweep(small_spec, tmp_path / "out", scheduler=server.address)
    assert not (tmp_path / "out").exists()


# --- 5. backend and method; advice in the spec's keys -----------------------------------------

def test_a_method_the_backend_does_not_run_is_refused_in_spec_keys():
    with pytest.raises(ParameterError) as err:
        _spec({"operating.input_speed": [30.0, 40.0]}, backend="exudyn",
              set={"solver.t_end": 0.05, "solver.method": "radau"})
    text = str(err.value)
    assert text.startswith("case 0 (") and "not supported by the exudyn backend" in text
    assert '"solver.method" = "generalized-alpha"' in text and 'backend = "numpy"' in text and "--" not in text
    with pytest.raises(ParameterError, match=r"case 1 \(solver.method='bdf'\)"):
        _spec({"solver.method": ["rk4", "bdf"]}, backend="exudyn")


def test_run_errors_name_the_spec_keys_not_the_simulate_options(tmp_path, small_spec):
    from exudyn_gearbox.sweep.engine import _record

    unstable = ("simulation unstable: y_r1 became non-finite at t = 0.01 s with dt = 1e-05 s; reduce the step "
                "(try --dt 2.5e-06) or use a stiff solver (--method radau)")
    text = spec_advice(unstable)
    assert "--" not in text and '(try "solver.dt" = 2.5e-06)' in text and '("solver.method" = "radau")' in text
    assert text.endswith('(keys of the sweep spec: "solver.dt" in [set], "solver.method" in [set] or [axes])')
    stiff = spec_advice("use an implicit solver (--method radau or bdf on numpy) or a smaller --dt")
    assert stiff.startswith('use an implicit solver ("solver.method" = "radau" or bdf on numpy) '
                            'or a smaller "solver.dt"')
    assert spec_advice("no options here") == "no options here"
    writer = DatasetWriter(tmp_path / "out", small_spec)
    _record(small_spec, writer, small_spec.cases[0], {"error": unstable})
    writer.close()
    assert read_journal(tmp_path / "out" / JOURNAL)[0]["error"] == text
