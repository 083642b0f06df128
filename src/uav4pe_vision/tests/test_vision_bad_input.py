"""Bad images are ValueErrors that name the function, the expected shape and dtype, and what came instead (never an
AttributeError, an IndexError or a raw cv2.error); the vision modules import everything at module load."""
import ast
import pathlib

import numpy as np
import pytest

from uav4pe_environments.camera_model import PinholeCamera
from uav4pe_vision import markers
from uav4pe_vision.markers import MarkerConfig, MarkerDetector
from uav4pe_vision.pipeline import VisionPipeline
from uav4pe_vision.surface import classify_surface

CAMERA = PinholeCamera(64, 48, 50.0, 50.0, 32.0, 24.0)

BAD = [
    (None, "got NoneType (cv2.imread returns None for a file it cannot read)"),
    ("frame.png", "got str"),
    (np.zeros(10, np.uint8), "got uint8 array of shape (10,)"),
    (np.zeros((48, 64, 3), np.float32), "got float32 array of shape (48, 64, 3)"),
    (np.zeros((48, 64, 4), np.uint8), "got uint8 array of shape (48, 64, 4)"),
    (np.zeros((0, 0, 3), np.uint8), "got an empty image of shape (0, 0, 3)"),
    (np.zeros((48, 0, 3), np.uint8), "got an empty image of shape (48, 0, 3)"),
]


@pytest.mark.parametrize("image, message", BAD)
def test_the_pipeline_names_what_it_expected(image, message):
    with pytest.raises(ValueError) as err:
        VisionPipeline(CAMERA).process(image)
    text = str(err.value)
    assert text.startswith("VisionPipeline.process: expected an rgb8 image: numpy uint8 array (H, W, 3)")
    assert message in text and "\n" not in text


@pytest.mark.parametrize("image, message", BAD)
def test_the_classifiers_name_what_they_expected(image, message):
    with pytest.raises(ValueError, match="classify_surface: expected an rgb8 image") as err:
        classify_surface(image)
    assert message in str(err.value)
    if image is not None and getattr(image, "ndim", 0) == 2:
        return
    with pytest.raises(ValueError, match=r"MarkerDetector.detect: expected .* or mono8 \(H, W\)") as err:
        MarkerDetector(MarkerConfig()).detect(image)
    assert message in str(err.value)


def test_mono_is_accepted_by_the_detector_and_an_empty_mono_image_is_not():
    assert MarkerDetector(MarkerConfig()).detect(np.zeros((48, 64), np.uint8)) == []
    with pytest.raises(ValueError, match=r"empty image of shape \(0, 64\)"):
        MarkerDetector(MarkerConfig()).detect(np.zeros((0, 64), np.uint8))


def test_no_module_imports_lazily():
    """A missing dependency shows when the module is imported, not at the first detection."""
    folder = pathlib.Path(markers.__file__).resolve().parent
    lazy = []
    for path in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lazy += ["%s:%d %s" % (path.name, inner.lineno, node.name) for inner in ast.walk(node)
                         if isinstance(inner, (ast.Import, ast.ImportFrom))]
    assert lazy == []
