"""``mute-slam bag-info BAG``: a ROS bag's topics, message types and counts, and what ``configs/rosbag.yaml``
would read from it, so a user knows which ``--data.*_topic`` options to pass."""

from __future__ import annotations

import argparse
from pathlib import Path


def main(argv: list[str]) -> int:
    from mute_slam.data.rosbag import TUM_CAMERA_INFO_TOPIC, TUM_COLOR_TOPIC, TUM_DEPTH_TOPIC, open_bag

    p = argparse.ArgumentParser(prog="mute-slam bag-info", description=__doc__)
    p.add_argument("bag", type=Path, help="a ROS 1 .bag file or a ROS 2 bag folder")
    args = p.parse_args(argv)
    reader = open_bag(args.bag)
    try:
        seconds = (reader.end_time - reader.start_time) * 1e-9 if reader.message_count else 0.0
        print(f"{args.bag}: ROS {2 if reader.is2 else 1} bag, {reader.message_count} messages over {seconds:.1f} s")
        topics = reader.topics
        width = max((len(name) for name in topics), default=5)
        for name, info in sorted(topics.items()):
            print(f"  {name:<{width}}  {info.msgtype:<34} {info.msgcount:>7}")
        defaults = {"--data.color_topic": TUM_COLOR_TOPIC, "--data.depth_topic": TUM_DEPTH_TOPIC,
                    "--data.camera_info_topic": TUM_CAMERA_INFO_TOPIC}
        missing = [f"{option} (default {topic})" for option, topic in defaults.items() if topic not in topics]
        if missing:
            print("configs/rosbag.yaml needs: " + ", ".join(missing))
        else:
            print("configs/rosbag.yaml reads it with its default topics")
    finally:
        reader.close()
    return 0
