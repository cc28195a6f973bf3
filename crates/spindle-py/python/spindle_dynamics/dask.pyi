import os
from typing import Any, Dict, List, Optional, Tuple, Union

PathLike = Union[str, os.PathLike[str]]

def run_sweep(
    sweep_file: PathLike,
    out_dir: PathLike,
    client: Any,
    *,
    full: bool = ...,
    catalogue: Optional[PathLike] = ...,
    yes: bool = ...,
    shard: Optional[Tuple[int, int]] = ...,
) -> List[Dict[str, Any]]: ...
