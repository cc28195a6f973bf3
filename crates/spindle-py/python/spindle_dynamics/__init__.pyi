import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]

class SpindleError(ValueError): ...

class Model:
    @staticmethod
    def load(path: PathLike, catalogue: Optional[PathLike] = ...) -> Model: ...
    @staticmethod
    def from_toml(text: str, catalogue: Optional[PathLike] = ...) -> Model: ...
    @property
    def origin(self) -> str: ...
    def modal(self, speed_rpm: Optional[float] = ..., n: int = ..., shapes: bool = ...) -> dict[str, Any]: ...
    def campbell(self, speeds_rpm: Union[str, Tuple[float, float, int]], n: int = ..., orders: str = ...) -> dict[str, Any]: ...
    def frf(
        self,
        input: Union[str, Sequence[str]],
        output: Union[str, Sequence[str]],
        fmax: float = ...,
        fmin: float = ...,
        points: int = ...,
        speed_rpm: Optional[float] = ...,
    ) -> dict[str, Any]: ...
    def unbalance(
        self,
        at: str,
        me: float,
        speeds_rpm: Union[str, Tuple[float, float, int]],
        probes: Union[str, Sequence[str]],
        phase_deg: float = ...,
    ) -> dict[str, Any]: ...
    def critical(
        self,
        max_rpm: Optional[float] = ...,
        points: int = ...,
        orders: str = ...,
        n: int = ...,
    ) -> dict[str, Any]: ...

def bearing(
    type: str,
    speed_rpm: float = ...,
    *,
    axial_displacement: Optional[float] = ...,
    axial_force: Optional[float] = ...,
    radial: Optional[Tuple[float, float]] = ...,
    tilt: Optional[Tuple[float, float]] = ...,
    defect: Union[None, str, Sequence[str]] = ...,
    cage_angle: float = ...,
    shaft_angle: float = ...,
    control: str = ...,
    catalogue: Optional[PathLike] = ...,
) -> dict[str, Any]: ...

class SimulationResult:
    time: npt.NDArray[np.float64]
    columns: dict[str, npt.NDArray[np.float64]]
    summary: dict[str, Any]
    warnings: list[str]
    files: list[str]
    def __getitem__(self, name: str) -> npt.NDArray[np.float64]: ...
    def to_array(self) -> npt.NDArray[np.float64]: ...

def simulate(
    case: Union[PathLike, Mapping[str, Any]],
    *,
    duration: Optional[float] = ...,
    dt: Optional[float] = ...,
    full: bool = ...,
    catalogue: Optional[PathLike] = ...,
    out: Optional[PathLike] = ...,
    base_dir: Optional[PathLike] = ...,
) -> SimulationResult: ...
def envelope(
    signal: npt.ArrayLike,
    fs: float,
    *,
    bearing: Optional[str] = ...,
    geometry: Union[None, str, Tuple[int, float, float, float]] = ...,
    shaft_hz: Optional[float] = ...,
    rpm: Optional[float] = ...,
    band: Union[None, str, Tuple[float, float]] = ...,
    prewhiten: bool = ...,
    min_bandwidth: float = ...,
    peaks: int = ...,
    kurtogram_map: bool = ...,
) -> dict[str, Any]: ...
def spectrum(
    signal: npt.ArrayLike,
    fs: float,
    *,
    window: str = ...,
    welch: Optional[int] = ...,
    overlap: float = ...,
    psd: bool = ...,
    fmax: Optional[float] = ...,
    peaks: int = ...,
) -> dict[str, Any]: ...
def read_signal(
    path: PathLike, var: Optional[str] = ..., fs: Optional[float] = ...
) -> Tuple[npt.NDArray[np.float64], dict[str, Any]]: ...
