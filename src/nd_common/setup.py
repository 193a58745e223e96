from setuptools import find_packages, setup

package_name = "nd_common"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    package_data={"nd_common": ["fastdds_profile.xml"]},
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="neuro-dynamic team",
    maintainer_email="team@neuro-dynamic.dev",
    description=(
        "Shared ROS 2 plumbing for the nd_* nodes: QoS, parameter schemas, stamps, "
        "lock-step joins, node runtime."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [

        ],
    },
)
