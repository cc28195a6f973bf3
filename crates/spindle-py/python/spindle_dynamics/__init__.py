"""spindle-dynamics in Python: machine-tool spindle models, Jones ball bearings, the
nonlinear time response with raceway defects, and envelope diagnosis, on numpy arrays.

Every function calls the Rust library (the same code as the ``spindle`` command line),
so the results are the command line's to the last bit and errors carry its messages,
raised as :class:`SpindleError` (a ``ValueError``). The GIL is released while the Rust
code runs, so threads and Dask workers compute in parallel.

Units are SI (m, N, s, rad, Pa) unless a name says otherwise: ``_rpm``, ``_hz``,
``_deg``, ``_mm``.

Submodules: :mod:`spindle_dynamics.sweep` (sweep files as case dicts, one case run,
the manifest), :mod:`spindle_dynamics.dask` (a sweep on a ``dask.distributed`` client).
"""

from __future__ import annotations

import os
import warnings as _warnings
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import SpindleError

__all__ = [
    "Model",
    "SpindleError",
    "SimulationResult",
    "bearing",
    "envelope",
    "read_signal",
    "simulate",
    "spectrum",
]

PathLike = Union[str, "os.PathLike[str]"]


def _signal(x: Any, name: str = "signal") -> np.ndarray:
    """A 1-D float64 array of ``x``: integers and floats are converted exactly (floats
    wider than 64 bits are refused); anything else raises ``TypeError``, another shape
    ``ValueError``. Empty arrays and non-finite samples are left to the library, which
    refuses them with the command line's message."""
    a = np.asarray(x)
    if a.dtype.kind not in "iuf" or (a.dtype.kind == "f" and a.dtype.itemsize > 8):
        raise TypeError(f"{name}: expected an array of real numbers (float64), got dtype {a.dtype}")
    if a.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of samples, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float64)


def _fs(fs: Any) -> float:
    if isinstance(fs, (bool, np.bool_)) or not isinstance(fs, (int, float, np.integer, np.floating)):
        raise TypeError(f"fs: expected a sampling rate in Hz (a number), got {type(fs).__name__}")
    return float(fs)


class Model:
    """A checked spindle model (data/spindles/FORMAT.md) and its bearing catalogue.

    Its methods are the command line's model verbs: :meth:`modal`, :meth:`campbell`,
    :meth:`frf`, :meth:`unbalance` and :meth:`critical`, with the command line's
    defaults (``--modes``, ``--fmin``, ``--points``...).

    Build it with :meth:`Model.load` or :meth:`Model.from_toml`.
    """

    __slots__ = ("_m",)

    def __init__(self, native: "_native.Model") -> None:
        self._m = native

    @staticmethod
    def load(path: PathLike, catalogue: Optional[PathLike] = None) -> "Model":
        """Reads and checks a model file; ``catalogue`` adds a bearing catalogue (TOML)
        to the built-in one."""
        return Model(_native.Model.load(os.fspath(path), None if catalogue is None else os.fspath(catalogue)))

    @staticmethod
    def from_toml(text: str, catalogue: Optional[PathLike] = None) -> "Model":
        """Parses and checks a model from TOML text."""
        return Model(_native.Model.from_toml(text, None if catalogue is None else os.fspath(catalogue)))

    @property
    def origin(self) -> str:
        """The model's path, or ``"<toml>"``."""
        return self._m.origin

    def modal(self, speed_rpm: Optional[float] = None, n: int = 10, shapes: bool = False) -> dict:
        """Modes at ``speed_rpm`` (default: the model's ``speed_rpm``), as ``spindle modal --json``:
        ``frequencies_hz`` (damped, numpy), ``damping_ratios`` (numpy), ``whirl``
        (forward/backward/mixed/none per mode), ``kinds``, ``undamped_frequencies_hz``,
        ``bearings`` (static forces in N and N·m, stiffnesses in N/m) and, with
        ``shapes=True``, the undamped mode shapes along each beam (``x`` in m,
        displacements scaled to a largest translation of 1)."""
        r = self._m.modal(speed_rpm, _count(n, "n"), bool(shapes))
        for k in ("frequencies_hz", "damping_ratios", "undamped_frequencies_hz"):
            r[k] = np.asarray(r[k], dtype=np.float64)
        return r

    def campbell(self, speeds_rpm: Union[str, Tuple[float, float, int]], n: int = 8, orders: str = "1") -> dict:
        """Campbell diagram over ``speeds_rpm`` = ``(FROM, TO, COUNT)`` in rpm (or the
        command line's ``"FROM:TO:COUNT"``), the modes tracked across speeds by their
        shapes (MAC): ``speeds_rpm`` (numpy, COUNT), ``frequencies_hz`` /
        ``damping_ratios`` (numpy, COUNT x n, one column per tracked mode), ``whirl``,
        ``tracks``, and the ``crossings`` (critical speeds, rpm) with the excitation
        ``orders`` (comma-separated, e.g. ``"1,2"``; ``"none"`` for none)."""
        r = self._m.campbell(_speeds(speeds_rpm), _count(n, "n"), str(orders))
        r["speeds_rpm"] = np.asarray(r["speeds_rpm"], dtype=np.float64)
        for k in ("frequencies_hz", "damping_ratios"):
            r[k] = np.asarray(r[k], dtype=np.float64)
        return r

    def frf(
        self,
        input: Union[str, Sequence[str]],
        output: Union[str, Sequence[str]],
        fmax: float = 3000.0,
        fmin: float = 1.0,
        points: int = 1500,
        speed_rpm: Optional[float] = None,
    ) -> dict:
        """Receptance from a force (or moment) at ``input`` to the displacement (or
        rotation) at ``output``, each ``"BEAM@X:DIR"`` (X in m, DIR one of x, y, z, ry,
        rz), on ``points`` frequencies from ``fmin`` to ``fmax`` (Hz):
        ``frequency_hz``, ``magnitude`` (m/N, rad/N, m/(N·m) or rad/(N·m)) and
        ``phase_rad`` as numpy arrays, and the largest ``peaks`` (Hz, magnitude), for
        the first pair; with lists of inputs and outputs, every pair in ``pairs``."""
        ins = [input] if isinstance(input, str) else list(input)
        outs = [output] if isinstance(output, str) else list(output)
        r = self._m.frf(ins, outs, float(fmin), float(fmax), _count(points, "points"), speed_rpm)
        for k in ("frequency_hz", "magnitude", "phase_rad"):
            r[k] = np.asarray(r[k], dtype=np.float64)
        return r

    def unbalance(
        self,
        at: str,
        me: float,
        speeds_rpm: Union[str, Tuple[float, float, int]],
        probes: Union[str, Sequence[str]],
        phase_deg: float = 0.0,
    ) -> dict:
        """Steady-state response to an unbalance, as ``spindle unbalance --json``: ``me``
        (kg·m, mass times eccentricity, e.g. 1e-5 for 10 g·mm) at ``at`` = ``"BEAM@X"``
        (X in m, on a rotating beam), at angle ``phase_deg`` (degrees, from +y towards
        +z at t = 0), linearised about the static preloaded state with the bearings'
        tangent at each speed of ``speeds_rpm`` = ``(FROM, TO, COUNT)`` in rpm (or the
        command line's ``"FROM:TO:COUNT"``), seen at each of ``probes``
        (``"BEAM@X:DIR"``, DIR one of x, y, z, ry, rz).

        Returns the report with ``speeds_rpm`` (numpy, COUNT), ``me_kg_m``, ``at``,
        ``phase_deg``, ``phase_convention`` and ``probes``: per probe ``probe``,
        ``amplitude`` (numpy, m, or rad for ry/rz), ``phase_deg`` (numpy, degrees in
        (-180, 180]: the probe moves as ``amplitude * cos(w t + phase)``, w = 2 pi rpm /
        60), ``re`` and ``im`` (numpy, the complex amplitude's parts, m or rad),
        ``response`` (numpy complex128, ``re + 1j * im``) and ``peak`` (largest
        amplitude, its speed in rpm)."""
        ps = [probes] if isinstance(probes, str) else list(probes)
        r = self._m.unbalance(str(at), _real(me, "me"), _real(phase_deg, "phase_deg"), _speeds(speeds_rpm), ps)
        r["speeds_rpm"] = np.asarray(r["speeds_rpm"], dtype=np.float64)
        for p in r["probes"]:
            for k in ("amplitude", "phase_deg", "re", "im"):
                p[k] = np.asarray(p[k], dtype=np.float64)
            p["response"] = p["re"] + 1j * p["im"]
        return r

    def critical(
        self,
        max_rpm: Optional[float] = None,
        points: int = 41,
        orders: str = "1",
        n: int = 8,
    ) -> dict:
        """Undamped critical speeds, as ``spindle critical --json``: where a tracked
        undamped mode's frequency equals ``order x speed`` for each excitation order of
        ``orders`` (comma-separated, e.g. ``"1,2"``; 1 = synchronous), searched on
        ``points`` speeds from 0 to ``max_rpm`` (rpm; default the lowest
        ``limiting_speed_rpm`` of the model's bearings, required for a model without
        bearings) with ``n`` modes tracked by shape, each crossing refined by Brent's
        method.

        Returns ``critical_speeds`` (the crossings table, ascending: per crossing
        ``order``, ``rpm``, ``frequency_hz``, ``whirl``, ``kind``, ``track``,
        ``interpolated_rpm``, ``bracket_rpm`` and ``evaluations``), ``orders``,
        ``max_rpm`` and ``campbell`` (the undamped diagram of the grid: ``speeds_rpm``
        as numpy and ``tracks`` with numpy ``frequencies_hz`` in Hz)."""
        r = self._m.critical(str(orders), None if max_rpm is None else _real(max_rpm, "max_rpm"),
                             _count(points, "points"), _count(n, "n"))
        r["campbell"]["speeds_rpm"] = np.asarray(r["campbell"]["speeds_rpm"], dtype=np.float64)
        for t in r["campbell"]["tracks"]:
            for k in ("frequencies_hz", "damping_ratios", "mac"):
                t[k] = np.asarray(t[k], dtype=np.float64)
        return r

    def __repr__(self) -> str:
        return f"Model({self.origin!r})"


def _speeds(speeds_rpm: Any) -> str:
    """A speed range as the command line's FROM:TO:COUNT."""
    if isinstance(speeds_rpm, str):
        return speeds_rpm
    return ":".join(_num_text(v) for v in speeds_rpm)


def _real(v: Any, name: str) -> float:
    """A real number (int or float, not bool); NaN and infinities are left to the
    library, which refuses them with the command line's message."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a number, got {type(v).__name__}")
    return float(v)


def _count(n: Any, name: str) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"{name} = {n!r}: expected a non-negative integer")
    return int(n)


def _num_text(v: Any) -> str:
    """A number as the command line would be given it (shortest exact repr)."""
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    return repr(float(v))


def bearing(
    type: str,
    speed_rpm: float = 0.0,
    *,
    axial_displacement: Optional[float] = None,
    axial_force: Optional[float] = None,
    radial: Optional[Tuple[float, float]] = None,
    tilt: Optional[Tuple[float, float]] = None,
    defect: Union[None, str, Sequence[str]] = None,
    cage_angle: float = 0.0,
    shaft_angle: float = 0.0,
    control: str = "both",
    catalogue: Optional[PathLike] = None,
) -> dict:
    """The Jones state of one bearing of the catalogue, as ``spindle bearing --json``.

    Give exactly one of ``axial_displacement`` (m) and ``axial_force`` (N, solved for the
    displacement); ``radial`` = (uy, uz) in m, ``tilt`` = (ry, rz) in rad, ``defect`` one
    or more ``"outer|inner:LENGTH@ANGLE_DEG[:DEPTH]"`` (m, deg, m), ``cage_angle`` and
    ``shaft_angle`` in rad. Returns ``forces`` (numpy, 5: Fx, Fy, Fz in N, My, Mz in
    N·m), ``stiffness`` (numpy 5x5, the tangent d(force)/d(displacement) in N/m, N, N·m),
    ``balls`` (per-ball azimuth in rad, contact loads in N and angles in rad),
    ``frequencies_hz`` and ``frequencies_nominal_hz`` (shaft, ftf, bsf, bpfo, bpfi),
    ``delta``, ``warnings`` and the rest of the report.
    """
    defects = [] if defect is None else [defect] if isinstance(defect, str) else list(defect)
    r = _native.bearing(
        type,
        float(speed_rpm),
        axial_displacement,
        axial_force,
        None if radial is None else tuple(float(v) for v in radial),
        None if tilt is None else tuple(float(v) for v in tilt),
        defects,
        float(cage_angle),
        float(shaft_angle),
        control,
        None if catalogue is None else os.fspath(catalogue),
    )
    r["forces"] = np.asarray(r["forces"], dtype=np.float64)
    r["stiffness"] = np.asarray(r["stiffness"], dtype=np.float64)
    r["delta"] = np.asarray(r["delta"], dtype=np.float64)
    return r


class SimulationResult:
    """The response of :func:`simulate`.

    ``time`` (s) and ``columns`` (name -> numpy array, the columns of signals.npy in
    their units: m, rad, m/s, m/s^2, N/m...), ``summary`` (the dict of summary.json),
    ``warnings`` (the input warnings that ``spindle simulate`` prints) and ``files``
    (what was written to ``out``)."""

    __slots__ = ("time", "columns", "summary", "warnings", "files")

    def __init__(self, columns: dict, summary: dict, warnings: list, files: list) -> None:
        self.time: np.ndarray = columns["t"]
        self.columns: dict = {k: v for k, v in columns.items() if k != "t"}
        self.summary: dict = summary
        self.warnings: list = warnings
        self.files: list = files

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time if name == "t" else self.columns[name]

    def to_array(self) -> np.ndarray:
        """All columns, ``t`` first, as one (samples x columns) array (signals.npy)."""
        return np.column_stack([self.time, *self.columns.values()])

    def __repr__(self) -> str:
        return f"SimulationResult({len(self.time)} samples, columns {list(self.columns)})"


def simulate(
    case: Union[PathLike, Mapping[str, Any]],
    *,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    full: bool = False,
    catalogue: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
    base_dir: Optional[PathLike] = None,
) -> SimulationResult:
    """Runs a case (a case file, data/cases/FORMAT.md, or the same as a dict) as
    ``spindle simulate`` does: ``duration`` (s) and ``dt`` (s) override the case's,
    ``full`` integrates the full FE model instead of the reduced one, ``out`` also writes
    signals.csv, signals.npy and summary.json there. A dict's relative ``model`` path is
    relative to ``base_dir`` (default: the working directory). Input warnings are issued
    as Python warnings."""
    c = dict(case) if isinstance(case, Mapping) else os.fspath(case)
    cols, summary, warns, files = _native.simulate(
        c,
        duration,
        dt,
        bool(full),
        None if catalogue is None else os.fspath(catalogue),
        None if out is None else os.fspath(out),
        None if base_dir is None else os.fspath(base_dir),
    )
    for w in warns:
        _warnings.warn(w, stacklevel=2)
    return SimulationResult(cols, summary, warns, files)


def envelope(
    signal: Any,
    fs: float,
    *,
    bearing: Optional[str] = None,
    geometry: Union[None, str, Tuple[int, float, float, float]] = None,
    shaft_hz: Optional[float] = None,
    rpm: Optional[float] = None,
    band: Union[None, str, Tuple[float, float]] = None,
    prewhiten: bool = True,
    min_bandwidth: float = 0.0,
    peaks: int = 10,
    kurtogram_map: bool = False,
) -> dict:
    """Squared-envelope analysis of ``signal`` (1-D, sampled at ``fs`` Hz), as
    ``spindle envelope --json``.

    With a bearing (``bearing`` = a catalogue name, or ``geometry`` = (balls, ball
    diameter mm, pitch diameter mm, contact angle deg)) and the shaft speed
    (``shaft_hz`` or ``rpm``), the fault identification: ``verdict``, ``families``
    (evidence per fault family), ``fault_frequencies_hz``, ``notes``. Always: ``band_hz``
    (the demodulation band, the fast kurtogram's unless ``band`` = (lo, hi) Hz),
    ``peaks`` (Hz and squared-envelope amplitude) and ``envelope_spectrum`` with numpy
    ``frequency_hz`` and ``amplitude`` (whitened units^2, or signal units^2 with
    ``prewhiten=False``).
    """
    x = _signal(signal)
    if geometry is not None and not isinstance(geometry, str):
        geometry = ",".join(_num_text(v) for v in geometry)
    if band is not None and not isinstance(band, str):
        band = ":".join(_num_text(v) for v in band)
    return _native.envelope(
        x, _fs(fs), bearing, geometry, shaft_hz, rpm, band, bool(prewhiten), float(min_bandwidth),
        _count(peaks, "peaks"), bool(kurtogram_map),
    )


def spectrum(
    signal: Any,
    fs: float,
    *,
    window: str = "hann",
    welch: Optional[int] = None,
    overlap: float = 0.5,
    psd: bool = False,
    fmax: Optional[float] = None,
    peaks: int = 10,
) -> dict:
    """Amplitude-correct one-sided spectrum of ``signal`` (1-D, ``fs`` in Hz), as
    ``spindle spectrum --json``: of the whole record, or Welch-averaged over segments
    of ``welch`` samples (``psd=True``: the PSD in units^2/Hz). ``window`` is hann,
    flattop or rect. Returns ``frequency_hz`` and ``values`` (numpy, up to ``fmax`` Hz,
    default fs/2), ``peaks``, ``df_hz``, ``units``."""
    x = _signal(signal)
    return _native.spectrum(
        x, _fs(fs), window, None if welch is None else _count(welch, "welch"), float(overlap), bool(psd),
        None if fmax is None else float(fmax), _count(peaks, "peaks"),
    )


def read_signal(path: PathLike, var: Optional[str] = None, fs: Optional[float] = None) -> Tuple[np.ndarray, dict]:
    """Reads a signal file (.f64, .csv, .npy, .wav, MATLAB v5 .mat) as the diagnosis
    verbs do: ``(samples, info)``. ``var`` is the MAT variable (or ``struct.field``), the
    CSV column, the NPY column (an index, or a column name of a ``spindle simulate``
    output), or the WAV channel; ``fs`` (Hz) is needed when neither the file, its JSON
    sidecar nor a summary.json gives it. ``info`` has ``fs`` (Hz), ``shaft_hz``,
    ``geometry`` (SI), ``label`` and ``source``."""
    return _native.read_signal(os.fspath(path), var, None if fs is None else _fs(fs))
