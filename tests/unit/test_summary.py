"""The run summary is built from the channel registry (issue 23): each channel's summary roles
say what ``simulate`` reports of it, so the paper's gearbox keeps its summary and a user's own
topology gets the summary of the channels it has (the code before looked up ``a_r1``,
``delta_a`` and ``mesh_*`` by name and raised KeyError without them)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from exudyn_gearbox.model.components import Channel, Component, Dof, LinearLink, Node
from exudyn_gearbox.summary import (
    channel_lines,
    channels_with_role,
    simulation_summary,
    spectrum_channel,
    summary_channel_names,
)


def test_the_paper_registry_gives_the_paper_summary(default_system):
    channels = default_system.channels
    assert channels_with_role(channels, "rms") == ("a_r1", "delta_a", "misalignment")
    assert channels_with_role(channels, "mean") == ("delta_a", "misalignment", "mesh_stiffness", "mesh_force")
    assert spectrum_channel(channels) == "a_r1"
    # what simulate keeps for its summary, in this order (the tooth-contact channels last)
    assert summary_channel_names(channels) == ("a_r1", "delta_a", "misalignment", "mesh_stiffness",
                                               "mesh_force", "mesh_contact")
    with pytest.raises(ValueError, match="summary role 'peak'"):
        channels_with_role(channels, "peak")


def test_channel_lines_print_the_paper_summary_as_before(default_system):
    summary = {"rms": {"a_r1": 688.4788, "delta_a": 6.2331e-07, "misalignment": 1.84361e-06},
               "mean": {"delta_a": 4.2e-09, "misalignment": 1.58e-06, "mesh_stiffness": 423189133.5,
                        "mesh_force": 316.39965},
               "units": {"a_r1": "m/s^2", "delta_a": "m", "misalignment": "rad", "mesh_stiffness": "N/m",
                         "mesh_force": "N"},
               "frequency_resolution_hz": 13.33155579256099, "peaks_note": None, "input_speed_hz": 30.0,
               "mesh_frequency_hz": 690.0,
               "peaks": [{"freq_hz": 2066.3911478469536, "amplitude": 525.6522375068196, "unit": "m/s^2"}]}
    assert channel_lines(summary, default_system.channels) == [
        "RMS: a_r1 688.5 m/s^2, delta_a 6.233e-07 m, misalignment 1.844e-06 rad; mean mesh stiffness "
        "4.232e+08 N/m, mean mesh force 316.4 N",
        "largest spectral peaks of a_r1 (frequency resolution 13.3 Hz; a line lies within half a bin of its peak):",
        "     2070 Hz +- 6.7 Hz  (order 69, 2.99 f_m)  525.7 m/s^2",
    ]


def _oscillator(params, derived):
    """A user's own topology: one mass on a spring, loaded, with its acceleration as the
    summary's RMS and spectrum channel; no bearings, no mesh."""
    return [Component(name="oscillator", dofs=(Dof("y_m", "translation", "a mass on a spring"),),
                      nodes=(Node("mass", "coordinate", ("y_m",), 1.0),),
                      links=(LinearLink("k_m", "y_m", None, 4e6, 20.0),),
                      loads=(("y_m", 1.0),),
                      channels=(Channel("a_m", "m/s^2", "acceleration of the mass", "a", "y_m",
                                        ("rms", "spectrum")),))]


def test_a_topology_without_the_paper_channels_gets_the_summary_of_what_it_has(default_params, default_solver):
    from exudyn_gearbox.backends import numpy_backend
    from exudyn_gearbox.model.system import build_system

    system = build_system(default_params, components=_oscillator)
    result = numpy_backend.simulate(system, replace(default_solver, t_end=0.05))
    summary = simulation_summary(result, system.channels)
    assert list(summary["rms"]) == ["a_m"] and summary["mean"] == {} and summary["units"] == {"a_m": "m/s^2"}
    assert summary["rms"]["a_m"] > 0
    # its one line: the spring's natural frequency sqrt(k / m) / (2 pi) = 318.3 Hz, within half a bin
    assert abs(summary["peaks"][0]["freq_hz"] - 318.31) <= 0.5 * summary["frequency_resolution_hz"]
    assert summary["teeth_apart_fraction"] is None and summary["warnings"] == []
    lines = channel_lines(summary, system.channels)
    assert lines[0] == f"RMS: a_m {summary['rms']['a_m']:.4g} m/s^2"
    assert lines[1].startswith("largest spectral peaks of a_m ")
    assert summary_channel_names(system.channels) == ("a_m",)

    # a registry with no summary roles at all: a summary of nothing, and no lines about channels
    bare = tuple(replace(ch, summary=()) for ch in system.channels)
    empty = simulation_summary(result, bare)
    assert (empty["rms"], empty["mean"], empty["peaks"], empty["frequency_resolution_hz"]) == ({}, {}, [], None)
    assert channel_lines(empty, bare) == [] and summary_channel_names(bare) == ()
