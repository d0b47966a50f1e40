"""Tables of arrays as pandas DataFrames (pandas is optional)."""

from typing import Any, Dict, Optional, Sequence

_TEXT = ("id", "message", "from")


def to_dataframe(table: Dict[str, Any], fingers: Sequence[str], tasks: Optional[Sequence[str]] = None) -> Any:
    """One column per 1-D array; ``<task>_<name>`` per task of an ``(N, T)``
    array; ``<finger>_x`` ... (points) and ``<finger>_nx`` ... (normals) per
    finger of an ``(N, F, 3)`` array."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("a DataFrame needs pandas, which grasp_harness does not depend on: pip install pandas") from e
    import numpy

    out: Dict[str, Any] = {}
    for key, value in table.items():
        if key in _TEXT:
            out[key] = list(value)
            continue
        array = numpy.asarray(value)
        if array.ndim == 1:
            out[key] = array
        elif array.ndim == 2:
            names = list(tasks) if tasks else [str(k) for k in range(array.shape[1])]
            for k, name in enumerate(names):
                out[f"{name}_{key}"] = array[:, k]
        else:
            prefix = "n" if key == "normals" else ""
            for k, name in enumerate(fingers):
                for a, axis in enumerate("xyz"):
                    out[f"{name}_{prefix}{axis}"] = array[:, k, a]
    return pandas.DataFrame(out)
