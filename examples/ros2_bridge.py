#!/usr/bin/env python3
"""ROS 2 bridge for `sacpid drive`: camera topic in, /cmd_vel out.

    python3 examples/ros2_bridge.py --image /camera/image_raw/compressed -- \
        sacpid drive --model general --camera pipe:- --robot stdout --odom cmd

It starts the drive command given after `--`, writes each `sensor_msgs/CompressedImage`
(JPEG or PNG) to its stdin (best-effort QoS, latest frame only), reads the JSON-lines
commands from its stdout and publishes them as `geometry_msgs/Twist` on --cmd-vel
(linear.x = v m/s, angular.z = w rad/s). A stop, the end of drive, Ctrl-C or an error
publishes a zero Twist. Needs a sourced ROS 2 installation (rclpy); not exercised in CI.
"""
import argparse
import json
import subprocess
import sys
import threading

import rclpy
from geometry_msgs.msg import Twist
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CompressedImage


def main():
    argv = sys.argv[1:]
    if "--" not in argv:
        sys.exit("usage: ros2_bridge.py [--image TOPIC] [--cmd-vel TOPIC] -- sacpid drive ...")
    split = argv.index("--")
    p = argparse.ArgumentParser()
    p.add_argument("--image", default="/camera/image_raw/compressed")
    p.add_argument("--cmd-vel", default="/cmd_vel")
    args = p.parse_args(argv[:split])
    drive = subprocess.Popen(argv[split + 1:], stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    rclpy.init()
    node = rclpy.create_node("sacpid_bridge")
    pub = node.create_publisher(Twist, args.cmd_vel, 10)

    def publish(v, w):
        t = Twist()
        t.linear.x, t.angular.z = float(v), float(w)
        pub.publish(t)

    def on_image(msg):
        try:
            drive.stdin.write(bytes(msg.data))
            drive.stdin.flush()
        except BrokenPipeError:
            pass

    node.create_subscription(CompressedImage, args.image, on_image, qos_profile_sensor_data)

    def commands():
        for line in drive.stdout:
            try:
                m = json.loads(line)
            except ValueError:
                publish(0.0, 0.0)
                continue
            publish(0.0, 0.0) if m.get("stop") else publish(m["v"], m["w"])
        publish(0.0, 0.0)

    reader = threading.Thread(target=commands, daemon=True)
    reader.start()
    try:
        while rclpy.ok() and drive.poll() is None:
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        if drive.poll() is None:
            drive.send_signal(2)  # drive answers Ctrl-C with a stop
            drive.wait(timeout=5)
        reader.join(timeout=1)
        publish(0.0, 0.0)
        node.destroy_node()
        rclpy.shutdown()
    sys.exit(drive.returncode or 0)


if __name__ == "__main__":
    main()
