#!/usr/bin/env python3
"""Write the robot-log test files of tests/data/ros2/ with the official Python writers
(`pip install mcap mcap-ros2-support pillow lz4 zstandard`), from five of the shared real
frames (r2d2_001..005, isala404/R2D2, MIT licence; copied here as ../ros2/frames/*.png):

- bag_compressed.mcap: a rosbag2-style MCAP (ros2msg schemas, CDR, zstd chunks):
  sensor_msgs/msg/CompressedImage (JPEG) on /camera/image_raw/compressed, nav_msgs/msg/Odometry
  on /odom before each frame, and one frame on a second image topic /camera2/image_raw/compressed
  (so that the frame topic must be chosen with --image-topic);
- json_compressed_lz4.mcap: the same JPEGs and velocities as foxglove.CompressedImage on
  /camera/image and sacpid.Velocity on /robot/velocity (JSON), lz4 chunks;
- bag_raw_lz4.mcap: sensor_msgs/msg/Image (rgb8, 80x60) on /camera/image_raw and
  geometry_msgs/msg/TwistStamped on /robot/twist (CDR, lz4 chunks);
- json_raw.mcap: the same 80x60 frames as PNG on /camera/image with the same velocities.

Run from the repository root: python3 tests/data/ros2/make.py
"""
import base64
import io
import json
import os

from mcap.writer import CompressionType, Writer
from mcap_ros2.writer import Writer as Ros2Writer
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
FRAMES = [os.path.join(HERE, "frames", f"r2d2_00{k}.png") for k in range(1, 6)]
VELOCITIES = [(0.0, 0.0), (0.12, 0.05), (0.25, -0.1), (0.3, 0.2), (0.31, -0.03)]

COMPRESSED = "std_msgs/Header header\nstring format\nuint8[] data\n================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
IMAGE = "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
HEADER_DEFS = "================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
VEC = "================================================================================\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
TWIST = "================================================================================\nMSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n"
ODOM = ("std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"
        + HEADER_DEFS
        + "================================================================================\nMSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n"
        + "================================================================================\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n"
        + "================================================================================\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
        + "================================================================================\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
        + "================================================================================\nMSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n"
        + TWIST + VEC)
TWIST_STAMPED = "std_msgs/Header header\ngeometry_msgs/Twist twist\n" + HEADER_DEFS + TWIST + VEC


def header(t):
    return {"stamp": {"sec": t // 10**9, "nanosec": t % 10**9}, "frame_id": "camera"}


def jpeg(path):
    buf = io.BytesIO()
    Image.open(path).convert("RGB").save(buf, format="JPEG", quality=85)
    return buf.getvalue()


def small(path):
    return Image.open(path).convert("RGB").resize((80, 60), Image.BILINEAR)


def twist(v, w):
    return {"linear": {"x": v, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": w}}


def bag_compressed(jpegs):
    with open(os.path.join(HERE, "bag_compressed.mcap"), "wb") as f:
        w = Ros2Writer(f, compression=CompressionType.ZSTD)
        img = w.register_msgdef("sensor_msgs/msg/CompressedImage", COMPRESSED)
        odom = w.register_msgdef("nav_msgs/msg/Odometry", ODOM)
        for k, (data, (v, om)) in enumerate(zip(jpegs, VELOCITIES)):
            t = 10**9 + k * 10**8
            w.write_message("/odom", odom, {"header": header(t - 1000), "child_frame_id": "base_link",
                "pose": {"pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                                  "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                         "covariance": [0.0] * 36},
                "twist": {"twist": twist(v, om), "covariance": [0.0] * 36}}, log_time=t - 1000)
            w.write_message("/camera/image_raw/compressed", img,
                            {"header": header(t), "format": "jpeg", "data": data}, log_time=t)
        w.write_message("/camera2/image_raw/compressed", img,
                        {"header": header(2 * 10**9), "format": "jpeg", "data": jpegs[0]}, log_time=2 * 10**9)
        w.finish()


def json_file(name, images, fmt, compression):
    with open(os.path.join(HERE, name), "wb") as f:
        w = Writer(f, compression=compression)
        w.start(profile="", library="make.py")
        si = w.register_schema("foxglove.CompressedImage", "jsonschema", b"{}")
        sv = w.register_schema("sacpid.Velocity", "jsonschema", b"{}")
        ci = w.register_channel("/camera/image", "json", si)
        cv = w.register_channel("/robot/velocity", "json", sv)
        for k, (data, (v, om)) in enumerate(zip(images, VELOCITIES)):
            t = 10**9 + k * 10**8
            w.add_message(cv, log_time=t - 1000, publish_time=t - 1000, sequence=k,
                          data=json.dumps({"v_x": v, "v_w": om}).encode())
            m = {"timestamp": {"sec": t // 10**9, "nsec": t % 10**9}, "frame_id": "camera",
                 "data": base64.b64encode(data).decode(), "format": fmt}
            w.add_message(ci, log_time=t, publish_time=t, sequence=k, data=json.dumps(m).encode())
        w.finish()


def bag_raw(frames):
    with open(os.path.join(HERE, "bag_raw_lz4.mcap"), "wb") as f:
        w = Ros2Writer(f, compression=CompressionType.LZ4)
        img = w.register_msgdef("sensor_msgs/msg/Image", IMAGE)
        tw = w.register_msgdef("geometry_msgs/msg/TwistStamped", TWIST_STAMPED)
        for k, (im, (v, om)) in enumerate(zip(frames, VELOCITIES)):
            t = 10**9 + k * 10**8
            w.write_message("/robot/twist", tw, {"header": header(t - 1000), "twist": twist(v, om)}, log_time=t - 1000)
            w.write_message("/camera/image_raw", img, {"header": header(t), "height": im.height, "width": im.width,
                "encoding": "rgb8", "is_bigendian": 0, "step": 3 * im.width, "data": im.tobytes()}, log_time=t)
        w.finish()


def main():
    jpegs = [jpeg(p) for p in FRAMES]
    bag_compressed(jpegs)
    json_file("json_compressed_lz4.mcap", jpegs, "jpeg", CompressionType.LZ4)
    frames = [small(p) for p in FRAMES]
    bag_raw(frames)
    pngs = []
    for im in frames:
        b = io.BytesIO()
        im.save(b, format="PNG")
        pngs.append(b.getvalue())
    json_file("json_raw.mcap", pngs, "png", CompressionType.NONE)


if __name__ == "__main__":
    main()
