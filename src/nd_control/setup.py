from setuptools import find_packages, setup

package_name = "nd_control"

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
        "Joint controllers: neuro-adaptive (two-layer NN, online tuning), PD, computed "
        "torque."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "nd_control = nd_control.node:main"
        ],
    },
)
