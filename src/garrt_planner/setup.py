from glob import glob

from setuptools import find_packages, setup

package_name = "garrt_planner"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="GARRT developers",
    maintainer_email="garrt@example.com",
    description="Grounding-aware RRT*, AIS kernel density, planner and density nodes, the garrt CLI.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "garrt = garrt_planner.cli:main",
            "density_node = garrt_planner.nodes.density_node:main",
            "planner_node = garrt_planner.nodes.planner_node:main",
            "lifecycle_manager = garrt_planner.nodes.lifecycle_manager:main",
        ],
    },
)
