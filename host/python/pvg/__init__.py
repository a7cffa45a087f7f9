"""pvg from Python: train, pack, inspect and evaluate guides, tick the core, read the logs.

Built from the same C++ as the `pvg` tools and the firmware core (docs/python.md); nothing
is re-implemented here. Arrays are numpy, with the unit in each field's name; errors are
raised as pvg.Error (a ValueError) with the C++ message, which names the file, line, field
or option at fault.

    import pvg
    guides = pvg.train(pvg.data_dir + "/demos")          # or a list of (N, 4) arrays
    image = pvg.pack(guides, sequence=1, created_unix_s=0)
    print(pvg.inspect(image)["verdict"])
    mean, jacobian, covariance = guides.evaluate(np.linspace(0, 1, 50), guide=0)
    out = pvg.Engine(guides, scalar="float").tick(q_rad, qd_radps)
"""
import numpy as _np

from ._core import Engine, Error, GuideSet, __version__, data_dir, inspect, pack, train
from ._core import _read_candump, _read_sim_log

__all__ = ["Engine", "Error", "GuideSet", "__version__", "data_dir", "inspect", "pack", "train",
           "read_candump", "read_sim_log"]


def read_candump(path, bus="fd", drives=7, cyclic="pvg-e2e"):
    """A candump -L log (as `pvg sim --canlog` or candump write it) as a structured array,
    one row per frame: time_s, line (in the file), id, extended, fd, brs, length, data
    (64 bytes, zero past `length`), and the protocol's classification: kind (the DBC
    message name, e.g. FEEDBACK, HOST_STATUS; empty for a frame the protocol does not
    define), node, protocol (True when classified). `bus`, `drives` and `cyclic` are the
    bus profile the log was recorded on."""
    c = _read_candump(str(path), bus, drives, cyclic)
    width = max([len(k) for k in c["kind"]] + [1])
    dtype = [("time_s", "f8"), ("line", "u4"), ("id", "u4"), ("extended", "?"), ("fd", "?"), ("brs", "?"),
             ("length", "u1"), ("data", "u1", (64,)), ("kind", f"U{width}"), ("node", "u1"), ("protocol", "?")]
    out = _np.zeros(len(c["time_s"]), dtype=dtype)
    for name, *_ in dtype:
        out[name] = c[name]
    return out


def read_sim_log(path):
    """A `pvg sim --log` CSV as a structured array, one row per control cycle, every field
    float64 and named with its unit: episode, t_s, q<j>_rad, x_m … zi_m (tool, person's aim),
    s<n>_phase, w<n>_weight, fx_n … hz_n (F_res, person's force), tau<j>_nm, contacts,
    collision, error_m (docs/simulation.md)."""
    names, columns = _read_sim_log(str(path))
    out = _np.zeros(len(columns[0]) if columns else 0, dtype=[(n, "f8") for n in names])
    for n, c in zip(names, columns):
        out[n] = c
    return out
