"""Where ``controller_manager_msgs`` comes from: the system's ROS 2 Jazzy, or the project's build.

ros2_control's interface package is not on PyPI. On a robot (or any machine with ROS 2 Jazzy and a
venv made with ``--system-site-packages``) the system package imports and is used as it is.
Elsewhere ``scripts/build_ros2_interfaces.sh`` (run by ``bash scripts/setup.sh all``) builds the
subset pupper_bt needs from ``src/controller_manager_msgs`` into ``build/ros2_interfaces/install``;
:func:`controller_manager_srv` then puts that build on ``sys.path`` and loads its typesupport
libraries (which the dynamic loader would otherwise look for only on ``LD_LIBRARY_PATH``, fixed
when the process started). ``PUPPER_BT_ROS2_INTERFACES`` names another install directory.
"""

from __future__ import annotations

import ctypes
import logging
import os
import sys
from pathlib import Path
from types import SimpleNamespace

from ..errors import BackendError

__all__ = ["INTERFACES_ENV", "controller_manager_msg", "controller_manager_srv", "install_dir"]

log = logging.getLogger("pupper_bt")

INTERFACES_ENV = "PUPPER_BT_ROS2_INTERFACES"
_PACKAGE = "controller_manager_msgs"
# The checkout's build (the package is installed editable, so this file sits in the checkout).
_DEFAULT_INSTALL = Path(__file__).resolve().parents[2] / "build" / "ros2_interfaces" / "install"
# Dependencies first: each library's DT_NEEDED must already be loaded when it is.
_LIBRARIES = (
    "rosidl_generator_c",
    "rosidl_typesupport_c",
    "rosidl_typesupport_cpp",
    "rosidl_typesupport_fastrtps_c",
    "rosidl_typesupport_fastrtps_cpp",
    "rosidl_typesupport_introspection_c",
    "rosidl_typesupport_introspection_cpp",
    "rosidl_generator_py",
)
_HINT = ("run `bash scripts/setup.sh all` (it builds them into build/ros2_interfaces), or use a "
         "venv made with --system-site-packages over ROS 2 Jazzy")


def install_dir() -> Path:
    """The colcon install directory searched when the system has no controller_manager_msgs."""
    return Path(os.environ.get(INTERFACES_ENV) or _DEFAULT_INSTALL)


def _add_build(prefix: Path) -> None:
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = prefix / "lib" / version / "site-packages"
    if not (site / _PACKAGE).is_dir():
        raise BackendError(f"the ROS 2 package {_PACKAGE} is not installed and {site} has no "
                           f"build of it: {_HINT}")
    if str(site) in sys.path:
        return
    for name in _LIBRARIES:
        path = prefix / "lib" / f"lib{_PACKAGE}__{name}.so"
        try:
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
        except OSError as exc:
            raise BackendError(f"cannot load {path.name} from {prefix} ({exc}): rebuild with "
                               f"`bash scripts/build_ros2_interfaces.sh`") from exc
    sys.path.insert(0, str(site))
    log.debug("ros2: using %s from %s", _PACKAGE, site)


def _import(kind: str):
    module_name = f"{_PACKAGE}.{kind}"
    try:
        return __import__(module_name, fromlist=["*"])
    except ImportError:
        pass
    _add_build(install_dir() / _PACKAGE)
    try:
        return __import__(module_name, fromlist=["*"])
    except ImportError as exc:
        raise BackendError(f"cannot import {module_name} ({exc}): {_HINT}") from exc


def controller_manager_srv() -> SimpleNamespace:
    """``SwitchController`` and ``ListControllers``; BackendError saying how to get them."""
    module = _import("srv")
    return SimpleNamespace(SwitchController=module.SwitchController,
                           ListControllers=module.ListControllers)


def controller_manager_msg() -> SimpleNamespace:
    """``ControllerState`` and ``ChainConnection``; BackendError saying how to get them."""
    module = _import("msg")
    return SimpleNamespace(ControllerState=module.ControllerState,
                           ChainConnection=module.ChainConnection)
