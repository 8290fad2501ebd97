"""Writes the cross-language fixture read by test_weights' "[cross]" test.

Usage: write_cross_fixture.py OUTPUT.sgw
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "weights_format", "python"))
import seamgen_weights as sw  # noqa: E402


def main(path):
    metadata = {
        "general.architecture": "seamgen-cross-test",
        "decoder.layers": 3,
        "big": -(1 << 63),
        "decoder.rope_theta": 10000.5,
        "decoder.tied": True,
        "encoder.causal": np.bool_(False),
        "encoder.widths": [4, -5, 1 << 40],
        "encoder.scales": [0.5, -1.25, 3],
        "labels": ["seam", "chart", "\u00e9t\u00e9"],
        "training.dataset": "cross-fixture",
        "training.steps": 1234,
        "training.date": "2025-01-31T12:00:00Z",
    }
    w = np.array([[1 + 2.0**-8, 1 + 3 * 2.0**-8, -2.5],
                  [np.finfo(np.float32).max, np.nan, -0.0]], dtype=np.float32)
    tensors = {
        "embed": (np.arange(12, dtype=np.float32) * 0.5 - 1).reshape(3, 4),
        "w_bf16": w,
        "ids": np.array([[1, -2], [3, 2**31 - 1]], dtype=np.int32),
        "q": np.array([-128, 127], dtype=np.int8),
        "mask": np.array([0, 255, 7], dtype=np.uint8),
        "half": np.array([0.5, -65504, 2.0**-24], dtype=np.float16),
        "scalar": np.array(3.25, dtype=np.float32),
        "empty": np.zeros((0, 5), dtype=np.float32),
    }
    sw.write(path, metadata, tensors, bf16={"w_bf16"})
    # The Python reader must agree with what it wrote.
    meta, back = sw.read(path)
    assert meta["labels"] == metadata["labels"] and meta["big"] == -(1 << 63)
    assert back["w_bf16"].dtype == np.float32 and back["w_bf16"][0, 1] == 1 + 2.0**-6


if __name__ == "__main__":
    main(sys.argv[1])
