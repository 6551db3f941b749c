"""A ROS 2 bag of a recorded episode, written by the Python MCAP tools, not by insideout.

Reads an `insideout record` file with `mcap` and `mcap-ros2-support`'s decoder (so our CDR
must decode as ROS 2's) and writes what a real cell's `ros2 bag record` would hold: only
`sensor_msgs/msg/JointState` on /joint_states and one `sensor_msgs/msg/Range` topic per
ranger, re-encoded by `mcap-ros2-support`'s own CDR encoder with the message definitions as
rosbag2 stores them. No sensor poses, truth or decisions: `insideout replay BAG --config
replay.json` must place the readings from the joint states with the robot's own model.

    python ros2_bag.py RECORDING.mcap BAG.mcap
"""

import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer

SEP = "=" * 80
TIME = "int32 sec\nuint32 nanosec\n"
HEADER = "builtin_interfaces/Time stamp\nstring frame_id\n"
DEPS = f"{SEP}\nMSG: std_msgs/Header\n{HEADER}{SEP}\nMSG: builtin_interfaces/Time\n{TIME}"
JOINT_STATE = (
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
    "float64[] effort\n" + DEPS
)
RANGE = (
    "uint8 ULTRASOUND=0\nuint8 INFRARED=1\nstd_msgs/Header header\nuint8 radiation_type\n"
    "float32 field_of_view\nfloat32 min_range\nfloat32 max_range\nfloat32 range\n" + DEPS
)


def header(h):
    return {"stamp": {"sec": h.stamp.sec, "nanosec": h.stamp.nanosec}, "frame_id": h.frame_id}


def convert(src, dst):
    """Copies the joint states and ranges of `src` into a fresh ROS 2 bag `dst`; returns the
    number of messages written."""
    n = 0
    with open(src, "rb") as f, open(dst, "wb") as out:
        reader = make_reader(f)
        factory = DecoderFactory()
        decoders = {}
        writer = Writer(out)
        js = writer.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE)
        rng = writer.register_msgdef("sensor_msgs/msg/Range", RANGE)
        for schema, channel, message in reader.iter_messages():
            if schema is None or channel.message_encoding != "cdr":
                continue
            if schema.id not in decoders:
                decoders[schema.id] = factory.decoder_for(channel.message_encoding, schema)
            msg = decoders[schema.id](message.data)
            if schema.name == "sensor_msgs/msg/JointState":
                body = {
                    "header": header(msg.header),
                    "name": list(msg.name),
                    "position": list(msg.position),
                    "velocity": list(msg.velocity),
                    "effort": list(msg.effort),
                }
                writer.write_message(channel.topic, js, body, message.log_time, message.publish_time, n)
            elif schema.name == "sensor_msgs/msg/Range":
                body = {
                    "header": header(msg.header),
                    "radiation_type": msg.radiation_type,
                    "field_of_view": msg.field_of_view,
                    "min_range": msg.min_range,
                    "max_range": msg.max_range,
                    "range": msg.range,
                }
                writer.write_message(channel.topic, rng, body, message.log_time, message.publish_time, n)
            else:
                continue
            n += 1
        writer.finish()
    return n


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    print(f"{convert(sys.argv[1], sys.argv[2])} messages written to {sys.argv[2]}")
