"""The people and programs around an emulated Pupper v3, as one test process (see emulator_fixture).

``python tests/emulator_driver.py [--joystick-topic T]`` reads one JSON command per line on stdin
and prints one JSON object per line on stdout:

* ``{"op": "joystick", "vx": .., "vy": .., "yaw": ..}``: the joystick (teleop_twist_joy at the
  joy node's 50 Hz autorepeat) holds these values on ``--joystick-topic`` until the next one;
  ``{"op": "joystick_off"}`` stops publishing (the controller unplugged).
* ``{"op": "stream", "topic": T, "vx": .., "vy": .., "yaw": .., "rate_hz": 20}`` publishes a Twist
  on T at that rate until ``{"op": "stop_stream", "topic": T}`` (another program's input).
* ``{"op": "buttons", "buttons": [...]}`` publishes one sensor_msgs/Joy (then all released).
* ``{"op": "emergency_stop"}``, ``{"op": "animation", "name": N}`` publish once.
* ``{"op": "switch", "id": I, "activate": [..], "deactivate": [..], "strictness": 2}`` and
  ``{"op": "list", "id": I}`` call the services; the answer is ``{"reply": I, ...}``.

It prints ``{"topic": "state", "t": .., "state": {...}}`` for every ``/pupper_emulator/state``,
``{"topic": "cmd_vel", ...}`` and ``{"topic": "active_source", ...}`` as heard on the wire,
``{"topic": "imu", "count": n, "t": ..}`` once a second, and ``{"ready": true}`` once the state
and both services are there. SIGINT/SIGTERM/end of stdin end it.
"""

from __future__ import annotations

import argparse
import json
import queue
import signal
import sys
import threading

from pupper_bt.clock import MonotonicClock
from pupper_bt.ros2.interfaces import controller_manager_srv
from pupper_bt.ros2.runtime import init_context, reliable_qos, shutdown_context

JOY_HZ = 50.0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--joystick-topic", default="/teleop_cmd_vel")
    parser.add_argument("--state-topic", default="/pupper_emulator/state")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    from geometry_msgs.msg import Twist
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu, Joy
    from std_msgs.msg import Empty, String

    srv = controller_manager_srv()
    clock = MonotonicClock()
    context = init_context()
    node = Node("emulator_driver", context=context)
    qos = reliable_qos(50)
    out_lock = threading.Lock()

    def emit(**data) -> None:
        with out_lock:
            print(json.dumps(data), flush=True)

    pubs: dict[str, object] = {}

    def publisher(kind, topic):
        key = f"{kind.__name__}:{topic}"
        if key not in pubs:
            pubs[key] = node.create_publisher(kind, topic, qos)
        return pubs[key]

    def twist(vx=0.0, vy=0.0, yaw=0.0):
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = float(vx), float(vy), float(yaw)
        return msg

    seen = {"state": False, "imu": 0}
    node.create_subscription(
        String, args.state_topic,
        lambda m: (seen.__setitem__("state", True),
                   emit(topic="state", t=clock.now(), state=json.loads(m.data))), qos)
    node.create_subscription(
        Twist, "/cmd_vel", lambda m: emit(topic="cmd_vel", t=clock.now(), vx=m.linear.x,
                                          vy=m.linear.y, yaw=m.angular.z), qos)
    node.create_subscription(
        String, "/cmd_vel_mux/active_source",
        lambda m: emit(topic="active_source", t=clock.now(), data=m.data), qos)
    node.create_subscription(Imu, "/imu_sensor_broadcaster/imu",
                             lambda m: seen.__setitem__("imu", seen["imu"] + 1),
                             qos_profile_sensor_data)
    switch = node.create_client(srv.SwitchController, "/controller_manager/switch_controller")
    listing = node.create_client(srv.ListControllers, "/controller_manager/list_controllers")

    streams: dict[str, dict] = {}  # topic -> {"msg", "period_s", "next_s"}
    commands: "queue.Queue[dict | None]" = queue.Queue()

    def read_stdin() -> None:
        for line in sys.stdin:
            if line.strip():
                commands.put(json.loads(line))
        commands.put(None)

    threading.Thread(target=read_stdin, daemon=True).start()

    def reply(future, ident, convert) -> None:
        try:
            emit(reply=ident, **convert(future.result()))
        except Exception as exc:  # the answer never came or could not be read
            emit(reply=ident, error=f"{type(exc).__name__}: {exc}")

    def handle(cmd: dict) -> bool:
        op = cmd["op"]
        if op == "joystick":
            streams[args.joystick_topic] = {"msg": twist(cmd.get("vx", 0), cmd.get("vy", 0),
                                                         cmd.get("yaw", 0)),
                                            "period_s": 1.0 / JOY_HZ, "next_s": 0.0}
        elif op == "joystick_off":
            streams.pop(args.joystick_topic, None)
        elif op == "stream":
            streams[cmd["topic"]] = {"msg": twist(cmd.get("vx", 0), cmd.get("vy", 0),
                                                  cmd.get("yaw", 0)),
                                     "period_s": 1.0 / float(cmd.get("rate_hz", 20.0)),
                                     "next_s": 0.0}
        elif op == "stop_stream":
            streams.pop(cmd["topic"], None)
        elif op == "buttons":
            pub = publisher(Joy, "/joy")
            pub.publish(Joy(buttons=[int(b) for b in cmd["buttons"]], axes=[0.0] * 8))
            pub.publish(Joy(buttons=[0] * len(cmd["buttons"]), axes=[0.0] * 8))
        elif op == "emergency_stop":
            publisher(Empty, "/emergency_stop").publish(Empty())
        elif op == "animation":
            publisher(String, "/animation_controller_py/animation_select").publish(
                String(data=cmd["name"]))
        elif op == "switch":
            request = srv.SwitchController.Request()
            request.activate_controllers = list(cmd.get("activate", []))
            request.deactivate_controllers = list(cmd.get("deactivate", []))
            request.strictness = int(cmd.get("strictness", srv.SwitchController.Request.STRICT))
            switch.call_async(request).add_done_callback(
                lambda f, i=cmd.get("id"): reply(f, i, lambda r: {"ok": r.ok,
                                                                   "message": r.message}))
        elif op == "list":
            listing.call_async(srv.ListControllers.Request()).add_done_callback(
                lambda f, i=cmd.get("id"): reply(f, i, lambda r: {"controllers": [
                    {"name": c.name, "state": c.state, "type": c.type,
                     "claimed_interfaces": list(c.claimed_interfaces)} for c in r.controller]}))
        else:
            emit(error=f"unknown op {op!r}")
        return True

    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    ready = False
    imu_report_s = clock.now()
    try:
        while context.ok():
            executor.spin_once(timeout_sec=0.005)
            now = clock.now()
            for topic, stream in list(streams.items()):
                if now >= stream["next_s"]:
                    publisher(Twist, topic).publish(stream["msg"])
                    stream["next_s"] = max(stream["next_s"] + stream["period_s"], now)
            if not ready and seen["state"] and switch.service_is_ready() \
                    and listing.service_is_ready():
                ready = True
                emit(ready=True, t=now)
            if now - imu_report_s >= 1.0:
                imu_report_s = now
                emit(topic="imu", t=now, count=seen["imu"])
            while True:
                try:
                    cmd = commands.get_nowait()
                except queue.Empty:
                    break
                if cmd is None:
                    return 0
                handle(cmd)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        shutdown_context(context)
    return 0


if __name__ == "__main__":
    sys.exit(main())
