"""colcon / ament_python packaging of the mreseat node graph.

The Python packages are symlinks to the repository's top-level packages (no copies), so
``colcon build`` installs exactly the code the tests run. Entry points are the node
``main()`` functions, so ``ros2 run mreseat <exec>`` and ``ros2 launch mreseat <file>`` work.
"""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "mreseat"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["mreseat_core*", "mreseat_iso2631*", "mreseat_plant*",
                                    "mreseat_design*", "mreseat_control*", "mreseat_msgs_py*",
                                    "mreseat_study*", "mreseat", "mreseat.*"]),
    package_data={
        "mreseat_plant": ["py.typed", "data/*.yaml", "data/*.csv"],
        "mreseat_control": ["py.typed", "data/*.yaml", "data/*.json"],
        "mreseat_msgs_py": ["py.typed"],
        "mreseat_core": ["py.typed"],
        "mreseat_iso2631": ["py.typed"],
        "mreseat_design": ["py.typed"],
        "mreseat_study": ["py.typed"],
        "mreseat": ["py.typed"],
    },
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.yaml")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="mreseat developers",
    maintainer_email="mreseat@example.org",
    description="MRE semi-active seat suspension node graph (plant, coil driver, controllers)",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "plant = mreseat.nodes.plant_node:main",
            "coil_driver = mreseat.nodes.coil_driver_node:main",
            "excitation = mreseat.nodes.excitation_node:main",
            "recorder = mreseat.nodes.recorder_node:main",
            "controller = mreseat.nodes.controller_node:main",
            "foxglove_bridge = mreseat.nodes.foxglove_bridge_node:main",
        ],
    },
)
