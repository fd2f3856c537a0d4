"""Writes a ROS 2 bag (MCAP, zstd chunks) of depth frames with a third-party writer.

Used by tests/import_mcap.rs, so that `vts import mcap` is tested on bags it did not write.
Input: a folder with manifest.json (width, height, fx, fy, cx, cy, distortion [k1, k2, p1,
p2, k3], stamps [s]), frames.bin (the frames' 16-bit mm samples, little-endian, one after
another) and ir.bin (their 16-bit amplitude, likewise). Output: BAG with
  /camera/depth/image_raw    sensor_msgs/msg/Image 16UC1 (mm)
  /camera/ir/image_raw       sensor_msgs/msg/Image mono16, each written before its depth
  /camera/depth/camera_info  sensor_msgs/msg/CameraInfo (plumb_bob)
  /camera/depth_float/image  sensor_msgs/msg/Image 32FC1 (m), the same frames
  /chatter                   std_msgs/msg/String, unrelated
Needs the PyPI packages mcap and mcap-ros2-support (.ci/run installs them).
"""

import array
import json
import struct
import sys

from mcap_ros2.writer import Writer

SEP = "=" * 80 + "\n"
TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
IMAGE = (
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
    "uint8 is_bigendian\nuint32 step\nuint8[] data\n" + SEP + HEADER + SEP + TIME
)
ROI = (
    "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\n"
    "uint32 height\nuint32 width\nbool do_rectify\n"
)
CAMERA_INFO = (
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
    "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
    "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n"
    + SEP + HEADER + SEP + TIME + SEP + ROI
)


def stamp(t):
    sec = int(t)
    return {"sec": sec, "nanosec": int(round((t - sec) * 1e9))}


def main(folder, bag):
    with open(f"{folder}/manifest.json") as f:
        m = json.load(f)
    w, h = m["width"], m["height"]
    samples = array.array("H")
    with open(f"{folder}/frames.bin", "rb") as f:
        samples.frombytes(f.read())
    assert sys.byteorder == "little", "frames.bin and the images are little-endian"
    ir = array.array("H")
    with open(f"{folder}/ir.bin", "rb") as f:
        ir.frombytes(f.read())
    n = w * h
    with open(bag, "wb") as out:
        writer = Writer(out)
        image = writer.register_msgdef("sensor_msgs/msg/Image", IMAGE)
        info = writer.register_msgdef("sensor_msgs/msg/CameraInfo", CAMERA_INFO)
        text = writer.register_msgdef("std_msgs/msg/String", "string data\n")
        fx, fy, cx, cy = m["fx"], m["fy"], m["cx"], m["cy"]
        for i, t in enumerate(m["stamps"]):
            ns = int(round(t * 1e9)) + 1
            header = {"stamp": stamp(t), "frame_id": "depth_optical"}
            frame = samples[i * n : (i + 1) * n]
            if i == 0:
                writer.write_message(
                    "/camera/depth/camera_info",
                    info,
                    {
                        "header": header,
                        "height": h,
                        "width": w,
                        "distortion_model": "plumb_bob",
                        "d": m["distortion"],
                        "k": [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
                        "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                        "p": [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
                        "binning_x": 0,
                        "binning_y": 0,
                        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
                    },
                    log_time=ns,
                )
                writer.write_message("/chatter", text, {"data": "hello"}, log_time=ns)
            writer.write_message(
                "/camera/ir/image_raw",
                image,
                {
                    "header": header,
                    "height": h,
                    "width": w,
                    "encoding": "mono16",
                    "is_bigendian": 0,
                    "step": 2 * w,
                    "data": ir[i * n : (i + 1) * n].tobytes(),
                },
                log_time=ns,
            )
            writer.write_message(
                "/camera/depth/image_raw",
                image,
                {
                    "header": header,
                    "height": h,
                    "width": w,
                    "encoding": "16UC1",
                    "is_bigendian": 0,
                    "step": 2 * w,
                    "data": frame.tobytes(),
                },
                log_time=ns,
            )
            metres = struct.pack(f"<{n}f", *(v / 1000.0 if v else float("nan") for v in frame))
            writer.write_message(
                "/camera/depth_float/image",
                image,
                {
                    "header": header,
                    "height": h,
                    "width": w,
                    "encoding": "32FC1",
                    "is_bigendian": 0,
                    "step": 4 * w,
                    "data": metres,
                },
                log_time=ns,
            )
        writer.finish()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
