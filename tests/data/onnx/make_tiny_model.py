#!/usr/bin/env python3
"""Write tiny_yolo.onnx: a "detector" whose output is a fixed YOLOv8-shaped tensor [1, 6, 4]
(4 candidates, 2 classes: tree, pole) whatever the image, plus 0 * mean(image) so the input is used.

Written with the `onnx` pip package (onnx 1.23.2, opset 13): python3 make_tiny_model.py
Candidates (cx, cy, w, h in the 64 x 64 input, score_tree, score_pole):
  (20, 20, 8, 16, 0.05, 0.9), (21, 20, 8, 16, 0.02, 0.8), (40, 10, 4, 4, 0.1, 0.0), (10, 50, 6, 12, 0.7, 0.1)
Decoded with score 0.25 / IoU 0.45: pole 0.9 at (16, 12)-(24, 28) and tree 0.7 at (7, 44)-(13, 56).

Also writes tiny_classifier.onnx: the same input, output [1, 10] (a classifier's logits, not a
detector's), for the "wrong output shape" error, and tiny_gray.onnx: the detector's output from a
one-channel [1, 1, 64, 64] input, for the "wrong input shape" error.
"""
import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

rows = np.array([
    [20, 20, 8, 16, 0.05, 0.9],
    [21, 20, 8, 16, 0.02, 0.8],
    [40, 10, 4, 4, 0.1, 0.0],
    [10, 50, 6, 12, 0.7, 0.1],
], dtype=np.float32)
constant = rows.T.reshape(1, 6, 4).copy()


def save(name, input_shape, output, output_shape, constant):
    """A model whose output is `constant` + 0 * mean(input) (so the input is used)."""
    nodes = [
        helper.make_node("ReduceMean", ["images"], ["mean"], keepdims=0),
        helper.make_node("Mul", ["mean", "zero"], ["zeroed"]),
        helper.make_node("Add", ["candidates", "zeroed"], [output]),
    ]
    graph = helper.make_graph(
        nodes,
        name,
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, input_shape)],
        [helper.make_tensor_value_info(output, TensorProto.FLOAT, output_shape)],
        initializer=[numpy_helper.from_array(constant, "candidates"), numpy_helper.from_array(np.array(0.0, dtype=np.float32), "zero")],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)], producer_name="georay tests")
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, __file__.replace("make_tiny_model.py", f"{name}.onnx"))
    print(f"wrote {name}.onnx")


save("tiny_yolo", [1, 3, 64, 64], "output0", [1, 6, 4], constant)
save("tiny_classifier", [1, 3, 64, 64], "logits", [1, 10], np.arange(10, dtype=np.float32).reshape(1, 10))
save("tiny_gray", [1, 1, 64, 64], "output0", [1, 6, 4], constant)
