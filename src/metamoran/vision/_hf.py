"""Shared steps of the transformers-based implementations (private).

Models are loaded only from a local directory written by ``save_pretrained`` (a
``config.json`` plus weights and ``preprocessor_config.json``), with
``local_files_only=True``: a hub id is never resolved and nothing is downloaded.
torch and transformers are imported here, lazily, so that ``import metamoran.vision``
works without them (they are the ``metamoran[vision]`` extra).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

_EXTRA_HINT = "torch and transformers (pip install 'metamoran[vision]')"


def import_torch() -> Any:
    """Import torch, or raise ImportError naming the extra to install."""
    try:
        import torch
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(f"this vision model needs {_EXTRA_HINT}") from exc
    return torch


def import_transformers() -> Any:
    """Import transformers, or raise ImportError naming the extra to install."""
    try:
        import transformers
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(f"this vision model needs {_EXTRA_HINT}") from exc
    return transformers


def resolve_device(device: str) -> str:
    """``"auto"`` -> ``"cuda"`` when a CUDA device is available else ``"cpu"``.

    Raises
    ------
    ValueError
        If ``device`` is not ``auto``, ``cpu``, ``cuda`` or ``cuda:<n>``, or CUDA is
        asked for and not available.
    """
    torch = import_torch()
    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if device == "cpu":
        return device
    if device == "cuda" or device.startswith("cuda:"):
        if not torch.cuda.is_available():
            raise ValueError(f"device {device!r} requested but torch sees no CUDA device")
        return device
    raise ValueError(f"device must be 'auto', 'cpu' or 'cuda[:n]', got {device!r}")


def read_model_type(model_dir: str | Path) -> str:
    """The ``model_type`` in ``model_dir/config.json``.

    Raises
    ------
    InputError
        If the directory or its ``config.json`` is missing or has no ``model_type``.
    """
    config_path = Path(model_dir) / "config.json"
    if not Path(model_dir).is_dir():
        raise InputError(model_dir, "model directory", expected="a local directory written "
                         "by save_pretrained", found="no such directory")
    if not config_path.is_file():
        raise InputError(config_path, "model config", expected="config.json",
                         found="no such file")
    try:
        config = json.loads(config_path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(config_path, "model config", expected="JSON",
                         found=type(exc).__name__) from exc
    model_type = config.get("model_type") if isinstance(config, dict) else None
    if not isinstance(model_type, str):
        raise InputError(config_path, "model_type", expected="a string", found=model_type)
    return model_type


def load_local_model(model_dir: str | Path, model_class_name: str,
                     model_types: tuple[str, ...], device: str) -> tuple[Any, Any, str]:
    """Load ``(model, image_processor, device)`` from a local directory, in eval mode.

    Parameters
    ----------
    model_dir : path-like
        Directory written by ``model.save_pretrained`` and ``processor.save_pretrained``.
    model_class_name : str
        The transformers class to instantiate, e.g. ``"Mask2FormerForUniversalSegmentation"``.
    model_types : tuple of str
        Accepted ``config.json`` ``model_type`` values.
    device : str
        ``auto``, ``cpu`` or ``cuda[:n]``.
    """
    model_dir = Path(model_dir)
    model_type = read_model_type(model_dir)
    if model_type not in model_types:
        raise InputError(model_dir / "config.json", "model_type",
                         expected=" or ".join(model_types), found=model_type)
    if not (model_dir / "preprocessor_config.json").is_file():
        raise InputError(model_dir / "preprocessor_config.json", "image processor config",
                         expected="preprocessor_config.json (processor.save_pretrained)",
                         found="no such file")
    transformers = import_transformers()
    resolved = resolve_device(device)
    model_class = getattr(transformers, model_class_name)
    model, loading_info = model_class.from_pretrained(
        str(model_dir), local_files_only=True, output_loading_info=True)
    missing = sorted(loading_info.get("missing_keys", ()))
    if missing:
        # A checkpoint of another head (e.g. DETR detection without the mask head) loads
        # with freshly initialised weights for the missing parts: refuse it.
        raise InputError(model_dir, f"weights for {model_class_name}",
                         expected="all parameters in the checkpoint",
                         found=f"{len(missing)} missing, e.g. {missing[0]}")
    model.to(resolved).eval()
    processor = transformers.AutoImageProcessor.from_pretrained(
        str(model_dir), local_files_only=True)
    return model, processor, resolved


def valid_region_hw(pixel_mask: Any, padded_hw: tuple[int, int]) -> tuple[int, int]:
    """Rows and columns of real image (not padding) in a bottom/right-padded input."""
    if pixel_mask is None:
        return padded_hw
    mask = np.asarray(pixel_mask.detach().cpu())[0].astype(bool)
    rows = int(mask.any(axis=1).sum())
    cols = int(mask.any(axis=0).sum())
    return rows, cols
