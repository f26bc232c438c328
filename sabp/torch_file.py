"""A file in torch.save's format, written without torch (a training job need not import it:
about 2.3 CPU s per job, docs/workflow.md).

``torch.load`` reads the result as it reads ``torch.save({"state_dict": {...}, "metadata":
{...}})``: a zip (stored, not compressed) holding the pickle ``data.pkl``, whose tensors are
``torch._utils._rebuild_tensor_v2`` of storages kept as the records ``data/<key>``, and the
format's ``version`` and ``byteorder``. The pickle names torch's functions (pickle's GLOBAL
opcode) without importing them; ``tests/test_torch_file.py`` loads the file with torch.
"""

from __future__ import annotations

import collections
import io
import pickle
import sys
import zipfile
from collections.abc import Mapping
from typing import Any

import numpy as np

ARCHIVE = "archive"  # the records' folder (torch.save to a buffer uses this name too)
FORMAT_VERSION = b"3\n"  # torch.save's serialization format version
_STORAGE_TYPES = {np.dtype(np.float32): "FloatStorage", np.dtype(np.float64): "DoubleStorage",
                  np.dtype(np.int64): "LongStorage"}
_FIXED_TIME = (1980, 1, 1, 0, 0, 0)  # zip entries' time: the same arrays give the same bytes


class _Global:
    """A module attribute that the pickle names (GLOBAL) and torch.load imports."""

    def __init__(self, module: str, name: str) -> None:
        self.module, self.name = module, name

    def __call__(self, *args: Any) -> Any:  # pickle's reduce wants a callable; never called
        raise TypeError(f"{self.module}.{self.name} is torch's: load the file with torch")


class _Storage:
    def __init__(self, key: str, array: np.ndarray) -> None:
        self.key, self.array = key, array


class _Tensor:
    def __init__(self, storage: _Storage) -> None:
        self.storage = storage


_REBUILD_TENSOR = _Global("torch._utils", "_rebuild_tensor_v2")


class _TorchPickler(pickle._Pickler):
    """The pure-Python pickler (its dispatch table can be extended): GLOBAL opcodes for
    ``_Global``, storages as persistent ids, tensors reduced as torch reduces them."""

    dispatch = pickle._Pickler.dispatch.copy()

    def _save_global(self, obj: _Global) -> None:
        self.write(pickle.GLOBAL + f"{obj.module}\n{obj.name}\n".encode("ascii"))
        self.memoize(obj)

    dispatch[_Global] = _save_global

    def persistent_id(self, obj: Any) -> Any:
        if isinstance(obj, _Storage):
            storage_type = _Global("torch", _STORAGE_TYPES[obj.array.dtype])
            return ("storage", storage_type, obj.key, "cpu", obj.array.size)
        return None

    def reducer_override(self, obj: Any) -> Any:
        if isinstance(obj, _Tensor):
            array = obj.storage.array
            strides = tuple(s // array.itemsize for s in array.strides)
            return (_REBUILD_TENSOR, (obj.storage, 0, array.shape, strides, False,
                                      collections.OrderedDict()))
        return NotImplemented


def state_file_bytes(state_dict: Mapping[str, np.ndarray], metadata: Mapping[str, Any]) -> bytes:
    """The bytes of ``torch.save({"state_dict": tensors, "metadata": metadata})``, the tensors
    being ``state_dict``'s arrays (float32, float64 or int64; copied, C-contiguous)."""
    if sys.byteorder != "little":
        raise RuntimeError("sabp.torch_file writes little-endian storages only")
    storages = []
    tensors = {}
    for name, array in state_dict.items():
        array = np.ascontiguousarray(array)
        if array.dtype not in _STORAGE_TYPES:
            raise TypeError(f"{name}: dtype {array.dtype} has no torch storage here "
                            f"(one of {', '.join(map(str, _STORAGE_TYPES))})")
        storage = _Storage(str(len(storages)), array)
        storages.append(storage)
        tensors[name] = _Tensor(storage)
    data = io.BytesIO()
    _TorchPickler(data, protocol=2).dump({"state_dict": tensors, "metadata": dict(metadata)})
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as archive:
        def record(name: str, payload: bytes) -> None:
            archive.writestr(zipfile.ZipInfo(f"{ARCHIVE}/{name}", _FIXED_TIME), payload)

        record("data.pkl", data.getvalue())
        record("byteorder", b"little")
        for storage in storages:
            record(f"data/{storage.key}", storage.array.tobytes())
        record("version", FORMAT_VERSION)
    return out.getvalue()
