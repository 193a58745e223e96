from setuptools import find_packages, setup

package_name = "nd_tools"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="neuro-dynamic team",
    maintainer_email="team@neuro-dynamic.dev",
    description=(
        "The nd command: orchestrator, rosbag2-layout MCAP recorder, "
        "echo/topics/record/play/info/plot, metrics."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "nd = nd_tools.cli:main",
            "nd_recorder = nd_tools.recorder_node:main"
        ],
    },
)
