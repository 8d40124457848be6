"""The lab's ROS 2 package (ament_python): ``colcon build --packages-select llm_pupper_sim``."""

from glob import glob

from setuptools import setup

package_name = "llm_pupper_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="pupper_bt",
    maintainer_email="pupper_bt@example.invalid",
    description="The lab's minimal Pupper simulator on pupper_bt's kinematic model",
    license="MIT",
    entry_points={
        "console_scripts": [
            "pupper_sim_node = llm_pupper_sim.pupper_sim_node:main",
            "pupper_marker_node = llm_pupper_sim.pupper_marker_node:main",
        ],
    },
)
