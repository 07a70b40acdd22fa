"""Reading float EXRs (Blender's renders) into numpy, rows from the top."""

import numpy as np


def read_exr(path) -> np.ndarray:
    """(H, W, 4) float32 RGBA; missing alpha reads as 1."""
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        channels = f.channels()
        if "RGBA" in channels:
            return np.asarray(channels["RGBA"].pixels, dtype=np.float32)
        if "RGB" in channels:
            rgb = np.asarray(channels["RGB"].pixels, dtype=np.float32)
            return np.concatenate([rgb, np.ones(rgb.shape[:2] + (1,), np.float32)], axis=-1)
        planes = []
        for name in ("R", "G", "B", "A"):
            key = next((k for k in channels if k.split(".")[-1] == name), None)
            planes.append(np.asarray(channels[key].pixels, dtype=np.float32) if key else None)
        shape = next(p.shape for p in planes if p is not None)
        planes = [p if p is not None else np.ones(shape, np.float32) for p in planes]
        return np.stack(planes, axis=-1)
