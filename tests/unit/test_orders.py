"""Computed order tracking (exudyn_gearbox/analysis/orders.py) and ``analyze --orders``: a
synthetic run-up, the paper gearbox at constant speed, the refusals, the figure."""

import json
import math

import numpy as np
import pytest

from exudyn_gearbox.analysis.orders import order_spectrum, track_orders
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.results import SimulationResult
from exudyn_gearbox.signal import amplitude_spectrum

# The signal of MathWorks' ``ordertrack`` documentation example: 600 Hz for 5 s, the reference
# speed rising linearly from 10 to 40 rev/s, orders 0.5, 1, 4, 6 with amplitudes 1/2, 1, sqrt(2), 2.
FS, T_END = 600.0, 5.0  # [Hz], [s]
ORDERS = (0.5, 1.0, 4.0, 6.0)
AMPLITUDES = (0.5, 1.0, math.sqrt(2.0), 2.0)  # [m/s^2]
NOISE = 0.05  # [m/s^2] standard deviation of the white noise added


def _run_up(decreasing: bool = False):
    t = np.arange(int(T_END * FS) + 1) / FS
    revolutions = 10.0 * t + 3.0 * t * t  # int_0^t (10 + 6 t) dt
    phi = 2.0 * np.pi * revolutions
    x = sum(a * np.sin(k * phi) for k, a in zip(ORDERS, AMPLITUDES))
    x = x + NOISE * np.random.default_rng(11).standard_normal(t.size)
    meta = {"channels": {"x": {"unit": "m/s^2"}, "tacho": {"unit": "rad"}, "y": {"unit": "m"},
                         "wobble": {"unit": "rad"}}}
    channels = {"x": x, "tacho": -phi if decreasing else phi, "y": x, "wobble": np.sin(phi)}
    return SimulationResult(t, channels, meta)


@pytest.fixture(scope="module")
def run_up_file(tmp_path_factory):
    return _run_up().save(tmp_path_factory.mktemp("orders") / "runup.npz")


def _json(run_cli, *args):
    proc = run_cli("analyze", *args, "--json")
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_run_up_lines_at_their_orders(run_cli, run_up_file):
    d = _json(run_cli, run_up_file, "--orders", "--reference", "tacho", "--channel", "x", "--transient", "0")
    assert d["schema"] == "exudyn_gearbox.orders/1" and d["reference"] == "tacho"
    revolutions = 10.0 * T_END + 3.0 * T_END**2  # 125
    assert d["revolutions"] == pytest.approx(revolutions, abs=1.0 / 60)  # one sample of 60 per revolution
    assert d["order_resolution"] == pytest.approx(1.0 / d["revolutions"])
    assert d["reference_speed_hz"] == pytest.approx([10.0, 40.0], rel=1e-9)
    assert d["samples_per_revolution"] == 60  # fs / f_min: as fine in time as the record at 10 rev/s
    assert d["nyquist_order"] == pytest.approx(FS / (2 * 40.0))
    found = sorted(d["orders"], key=lambda ln: ln["order"])
    # exactly the four lines: noise stays below the false-alarm threshold (p_fa = 1e-3 per spectrum)
    assert len(found) == 4
    for line, k, a in zip(found, ORDERS, AMPLITUDES):
        assert line["order"] == pytest.approx(k, abs=d["order_resolution"])  # within one order bin
        # 2 %: without noise the error is 1e-5 (interpolation after upsampling); the noise adds
        # about NOISE sqrt(3 / N) = 1e-3 m/s^2 per bin (N = 7500 Hann-windowed samples): 0.2 %
        # of the smallest line, the 2 % of the issue is 10 times that
        assert line["amplitude"] == pytest.approx(a, rel=0.02)
        assert line["unit"] == "m/s^2" and line["cause"] is None  # no shaft speeds in the file: no names


def test_run_up_plain_spectrum_smears_what_orders_resolve():
    """A plain FFT of the run-up spreads each line over its swept band k [10, 40] Hz: a linear
    chirp of rate r = 6 k Hz/s keeps only about 2 A / (T sqrt(r)) in any bin (0.07 A to 0.23 A
    here; measured 0.09 A to 0.26 A, where the neighbouring sweeps and the noise add), while the
    order spectrum gives A."""
    result = _run_up()
    spec = amplitude_spectrum(result, "x", t_start=0.0)
    orders = order_spectrum(result.time, result["x"], result["tacho"], channel="x", unit="m/s^2")
    for k, a in zip(ORDERS, AMPLITUDES):
        band = (spec.frequency >= 10.0 * k) & (spec.frequency <= 40.0 * k)
        assert spec.amplitude[band].max() < 0.3 * a
        near = np.abs(orders.order - k) <= 2 * orders.resolution
        assert orders.amplitude[near].max() > 0.8 * a  # the raw bin; Hann scalloping costs at most 15 %


def test_decreasing_reference_is_turned_round():
    result = _run_up(decreasing=True)
    forward = _run_up()
    a = track_orders(result, "x", reference="tacho", t_start=0.0)
    b = track_orders(forward, "x", reference="tacho", t_start=0.0)
    assert [ln.order for ln in a.lines] == pytest.approx([ln.order for ln in b.lines], rel=1e-9)
    assert [ln.amplitude for ln in a.lines] == pytest.approx([ln.amplitude for ln in b.lines], rel=1e-9)
    assert a.to_json()["orders"][0].keys() >= {"order", "amplitude", "unit", "cause"}


@pytest.mark.parametrize("args, message", [
    (("--reference", "tach"), "reference 'tach': the result holds no such channel (names are case-sensitive); "
                              "nearest: tacho"),
    (("--reference", "y"), "reference 'y': its unit is m, not rad"),
    (("--reference", "wobble"), "reference 'wobble': not strictly monotonic"),
    (("--reference", "tacho", "--max-order", "8"), "max order 8: above the Nyquist order 7.5 = fs / (2 f_max)"),
    (("--reference", "tacho", "--envelope", "100"), "--envelope '100': expected 'auto' or LOW-HIGH in Hz"),
])
def test_bad_order_inputs_refused_in_one_line(run_cli, run_up_file, tmp_path, args, message):
    plot = tmp_path / "o.png"
    proc = run_cli("analyze", run_up_file, "--channel", "x", "--orders", *args, "--plot", plot)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and proc.stdout == ""
    assert not plot.exists()


@pytest.mark.parametrize("flag, value", [("--reference", "tacho"), ("--max-order", "5")])
def test_order_flags_need_orders(run_cli, run_up_file, flag, value):
    proc = run_cli("analyze", run_up_file, "--channel", "x", flag, value)
    assert proc.returncode == 2 and f"{flag} belongs to the order spectrum: give --orders too" in proc.stderr


def test_too_few_revolutions_refused():
    result = _run_up()
    short = SimulationResult(result.time[:250], {k: v[:250] for k, v in result.channels.items()}, result.metadata)
    # 0.415 s, analysed from 25 % of it on: 10 t + 3 t^2 from 0.104 to 0.415 s is 3.58 revolutions
    with pytest.raises(ParameterError, match="turns 3.58 revolutions in the analysed part; order tracking needs at "
                                             "least 4"):
        track_orders(short, "x", reference="tacho")
    assert track_orders(short, "x", reference="tacho", t_start=0.0).spectrum.revolutions > 4.0


def test_text_and_figure(run_cli, run_up_file, tmp_path):
    plot = tmp_path / "orders.png"
    proc = run_cli("analyze", run_up_file, "--channel", "x", "--orders", "--reference", "tacho", "--max-order", "7",
                   "--plot", plot)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "channel x [m/s^2] against tacho" in out and "order resolution 0.008" in out
    assert "order lines (4 largest):" in out and f"written: {plot}" in out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- the paper gearbox at constant speed -----------------------------------------------------


@pytest.fixture(scope="module")
def gearbox_run(tmp_path_factory, run_cli):
    path = tmp_path_factory.mktemp("orders_gearbox") / "run.npz"
    proc = run_cli("simulate", "--t-end", "1", "--quiet", "--channels", "a_r1,delta_a,angle_input,angle_output",
                   "--out", path)
    assert proc.returncode == 0, proc.stderr
    return path


def test_gearbox_mesh_order_is_z1(run_cli, gearbox_run):
    spectrum = _json(run_cli, gearbox_run)  # the frequency spectrum of analyze
    orders = _json(run_cli, gearbox_run, "--orders")
    assert orders["reference"] == "angle_input" and orders["named_orders"]["f_m"] == pytest.approx(23.0)
    res = orders["order_resolution"]
    # 0.75 s analysed at 30 rev/s; the resampled record holds whole samples, so it falls short of
    # the span by less than one of its 3334 samples per revolution
    assert res == pytest.approx(1.0 / (0.75 * 30.0), rel=1e-3)
    top = orders["orders"][0]
    # the largest line of a_r1 is 3 f_m (docs/analysis.md), at order 69 = 3 z1; a line's order
    # is Hann-interpolated to well within half a bin
    assert top["cause"] == "3 f_m" and top["order"] == pytest.approx(69.0, abs=0.5 * res)
    by_cause = {ln["cause"]: ln for ln in orders["orders"]}
    f_m = next(ln for ln in spectrum["lines"] if ln["cause"] == "f_m")
    # at constant speed the order-23 line is the f_m line: same amplitude within 2 % (issue 25)
    assert by_cause["f_m"]["order"] == pytest.approx(f_m["frequency_hz"] / 30.0, abs=0.5 * res)
    assert by_cause["f_m"]["amplitude"] == pytest.approx(f_m["amplitude"], rel=0.02)
    assert by_cause["3 f_m"]["amplitude"] == pytest.approx(spectrum["lines"][0]["amplitude"], rel=0.02)


def test_gearbox_orders_of_the_gear_shaft(run_cli, gearbox_run):
    """Against the output shaft the mesh order is z2 = 81: the input-shaft orders times z2 / z1."""
    inp = _json(run_cli, gearbox_run, "--orders", "--channel", "delta_a", "--max-order", "300")
    out = _json(run_cli, gearbox_run, "--orders", "--channel", "delta_a", "--reference", "angle_output",
                "--max-order", "300")
    assert out["named_orders"]["f_m"] == pytest.approx(81.0)
    assert out["order_resolution"] == pytest.approx(inp["order_resolution"] * 81 / 23, rel=1e-3)  # whole samples
    ratio = 81.0 / 23.0
    for a, b in zip(inp["orders"][:5], out["orders"][:5]):
        assert b["cause"] == a["cause"]
        assert b["order"] == pytest.approx(a["order"] * ratio, abs=0.5 * out["order_resolution"])
        assert b["amplitude"] == pytest.approx(a["amplitude"], rel=0.02)


def test_gearbox_nonmonotonic_rad_channel_refused(run_cli, tmp_path_factory):
    path = tmp_path_factory.mktemp("orders_theta") / "run.npz"
    proc = run_cli("simulate", "--t-end", "0.2", "--quiet", "--channels", "a_r1,theta_pin", "--out", path)
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("analyze", path, "--orders", "--reference", "theta_pin")
    assert proc.returncode == 2 and "reference 'theta_pin': not strictly monotonic" in proc.stderr
    proc = run_cli("analyze", path, "--orders")  # the file lacks the default reference
    assert proc.returncode == 2 and "reference 'angle_input': the result holds no such channel" in proc.stderr


def test_envelope_orders_of_impulses_under_run_up(run_cli, tmp_path):
    """Impulses once per 1 / 3.57 revolution (a BPFO-like order) ring a 4 kHz resonance while the
    shaft runs up from 10 to 40 rev/s: the squared envelope of 3-5 kHz, order-tracked, has its
    largest line at order 3.57 and the next ones at its harmonics."""
    fs, t_end, order = 20000.0, 2.0, 3.57  # [Hz], [s], [cycles per revolution]
    t = np.arange(int(t_end * fs) + 1) / fs
    revs = 10.0 * t + 7.5 * t * t  # speed 10 + 15 t rev/s
    x = np.zeros(t.size)
    tau = np.arange(200) / fs
    ring = np.exp(-0.03 * 2 * np.pi * 4000.0 * tau) * np.sin(2 * np.pi * 4000.0 * tau)
    for i in np.searchsorted(revs, np.arange(1, int(revs[-1] * order)) / order):
        seg = ring[: t.size - i]
        x[i : i + seg.size] += seg
    x += 0.01 * np.random.default_rng(3).standard_normal(t.size)
    meta = {"channels": {"a_r1": {"unit": "m/s^2"}, "angle_input": {"unit": "rad"}}}
    path = SimulationResult(t, {"a_r1": x, "angle_input": 2 * np.pi * revs}, meta).save(tmp_path / "imp.npz")
    d = _json(run_cli, path, "--orders", "--envelope", "3000-5000")
    assert d["envelope"] == {"band_hz": [3000.0, 5000.0], "squared": True} and d["unit"] == "(m/s^2)^2"
    assert d["channel"] == "a_r1"
    assert d["max_order"] == pytest.approx(2000.0 / 40.0)  # the band width over the top speed
    lines = d["orders"]
    assert lines[0]["order"] == pytest.approx(order, abs=d["order_resolution"])
    harmonics = sorted(ln["order"] / order for ln in lines[1:3])
    assert harmonics == pytest.approx([2.0, 3.0], abs=2 * d["order_resolution"])  # within two bins of k order
    proc = run_cli("analyze", path, "--orders", "--envelope", "auto")
    assert proc.returncode == 2 and "--envelope auto with --orders: give the band as LOW-HIGH" in proc.stderr
    proc = run_cli("analyze", path, "--orders", "--envelope", "3000-12000")
    assert proc.returncode == 2 and "envelope band 3000-12000 Hz: must lie inside (0, fs/2 = 10000) Hz" in proc.stderr
