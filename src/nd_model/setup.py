from setuptools import find_packages, setup

package_name = "nd_model"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    package_data={"nd_model": ["robots/*/*.urdf", "robots/*/*.md", "robots/*/*.csv", "robots/*/*.yaml"]},
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="neuro-dynamic team",
    maintainer_email="team@neuro-dynamic.dev",
    description=(
        "The robots: URDF descriptions (three-link arm, Atlas and its generator), the Pinocchio "
        "RobotModel, model perturbation in memory."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [

        ],
    },
)
