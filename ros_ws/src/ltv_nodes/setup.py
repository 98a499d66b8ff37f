"""ament_python package ltv_nodes (layer src/3_nodes/): the sources are the repository's
``src/3_nodes/ltv_nodes/``, reached through the symlink ``ltv_nodes -> ../../../src/3_nodes/ltv_nodes``
next to this file (see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import find_packages, setup

package_name = 'ltv_nodes'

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
    description='LTV SIL ROS 2 nodes',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
            'plant = ltv_nodes.plant:main',
            'sensors = ltv_nodes.sensors:main',
            'gnc = ltv_nodes.gnc:main',
            'rcs = ltv_nodes.rcs:main',
            'recorder = ltv_nodes.recorder:main',
        ],
    },
)
