"""The whole vision pipeline, the annotated view, the image payload codecs and the benchmark command."""
import numpy as np
import pytest

from uav4pe_environments.camera import CameraConfig, DownwardCamera
from uav4pe_environments.maps import load_map
from uav4pe_environments.geometry import cell_to_world
from uav4pe_vision import bench
from uav4pe_vision.image_codec import ImageFormatError, encode_jpeg, image_from_compressed, image_from_raw
from uav4pe_vision.pipeline import VisionPipeline, annotate
from uav4pe_vision.surface import SurfaceType


@pytest.fixture(scope="module")
def camera():
    return DownwardCamera.from_grid_map(load_map("map-16A"), CameraConfig(), np.random.default_rng(3))


def test_target_view_gives_the_target_cell_and_the_surface(camera):
    x, y = cell_to_world(3, 3)
    pose = camera.pose(x, y, 0.7, 0.2)
    result = VisionPipeline(camera.camera).process(camera.render(pose), pose)
    assert result.target is not None and (result.target.cell_row, result.target.cell_col) == (3, 3)
    assert result.surface.surface_type == SurfaceType.UNKNOWN  # the floor around the marker


def test_without_a_pose_there_are_detections_but_no_fixes(camera):
    x, y = cell_to_world(3, 3)
    result = VisionPipeline(camera.camera).process(camera.render(camera.pose(x, y, 1.2)))
    assert [d.marker_id for d in result.detections] == [0]
    assert result.fixes == [] and result.target is None


def test_image_of_another_size_than_the_camera_model_is_rejected(camera):
    with pytest.raises(ValueError, match="camera model is 256x192"):
        VisionPipeline(camera.camera).process(np.zeros((100, 100, 3), np.uint8))


def test_annotation_draws_on_a_copy(camera):
    x, y = cell_to_world(3, 3)
    pose = camera.pose(x, y, 1.2)
    frame = camera.render(pose)
    before = frame.copy()
    out = annotate(frame, VisionPipeline(camera.camera).process(frame, pose))
    assert np.array_equal(frame, before) and out.shape == frame.shape and not np.array_equal(out, frame)


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8", "rgba8", "bgra8", "mono8"])
def test_raw_images_of_every_supported_encoding_become_rgb(encoding):
    rgb = np.random.default_rng(0).integers(0, 256, (6, 5, 3), dtype=np.uint8)
    if encoding == "mono8":
        rgb[:] = rgb[:, :, :1]
    channels = {"rgb8": rgb, "bgr8": rgb[:, :, ::-1], "mono8": rgb[:, :, 0],
                "rgba8": np.dstack([rgb, np.full((6, 5), 255, np.uint8)]),
                "bgra8": np.dstack([rgb[:, :, ::-1], np.full((6, 5), 255, np.uint8)])}[encoding]
    row_bytes = channels.reshape(6, -1)
    padded = np.hstack([row_bytes, np.zeros((6, 3), np.uint8)])  # a step with row padding
    out = image_from_raw(encoding, 6, 5, padded.shape[1], padded.tobytes())
    assert np.array_equal(out, rgb)


@pytest.mark.parametrize("fields, message", [
    (("yuv422", 4, 4, 8, bytes(32)), "unsupported encoding 'yuv422'"),
    (("rgb8", 4, 4, 8, bytes(48)), "step 8 is smaller than width 4 x 3"),
    (("rgb8", 4, 4, 12, bytes(40)), "data has 40 bytes, 48 expected"),
    (("rgb8", 0, 4, 12, b""), "empty"),
])
def test_malformed_raw_images_are_rejected_with_the_reason(fields, message):
    with pytest.raises(ImageFormatError, match=message):
        image_from_raw(*fields)


def test_jpeg_round_trip_and_corrupt_payloads():
    image = np.zeros((32, 48, 3), np.uint8)
    image[:, :24] = (200, 30, 30)
    decoded = image_from_compressed(encode_jpeg(image, 95))
    assert decoded.shape == image.shape and np.abs(decoded.astype(int) - image).mean() < 4
    with pytest.raises(ImageFormatError, match="could not be decoded"):
        image_from_compressed(b"not a jpeg at all")
    with pytest.raises(ImageFormatError, match="no data"):
        image_from_compressed(b"")


def test_benchmark_prints_render_and_detection_times_per_image_size(capsys):
    assert bench.main(["--frames", "10", "--sizes", "256x192", "640x480", "--cpu"]) == 0
    out = capsys.readouterr().out
    assert "CPU time" in out
    sections = out.split("\n== ")[1:]
    assert [s.split()[0] for s in sections] == ["256x192", "640x480"]
    for section in sections:
        for label in ("render", "detect (whole pipeline)", "surface type", "aruco", "aruco, OpenCV defaults"):
            line = next(l for l in section.splitlines() if l.strip().startswith(label))
            assert float(line.split("mean")[1].split()[0]) > 0.0
        assert "10 frames; target found in" in section


def test_benchmark_rejects_a_bad_image_size(capsys):
    with pytest.raises(SystemExit):
        bench.main(["--sizes", "640by480"])
    assert "image size '640by480': expected WIDTHxHEIGHT" in capsys.readouterr().err
