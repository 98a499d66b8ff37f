"""ament_python package ltv_engines (layer src/4_engines/): the sources are the repository's
``src/4_engines/ltv_engines/``, reached through the symlink ``ltv_engines -> ../../../src/4_engines/ltv_engines``
next to this file (see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import find_packages, setup

package_name = 'ltv_engines'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=[package_name, package_name + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='LTV SIL team',
    maintainer_email='ltv-sil@example.com',
    description='LTV SIL engines',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
        ],
    },
)
