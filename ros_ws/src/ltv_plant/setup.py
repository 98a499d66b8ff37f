"""ament_python package ltv_plant: the sources are the repository's top-level ``ltv_plant/``
folder, reached through the symlink ``ltv_plant -> ../../../ltv_plant`` next to this file
(see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import setup

package_name = 'ltv_plant'

setup(
    name=package_name,
    version='0.1.0',
    packages=[package_name],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='LTV SIL team',
    maintainer_email='ltv-sil@example.com',
    description='LTV SIL 6DOF plant and sensor/wind nodes',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
            'plant = ltv_nodes.plant:main',
            'sensors = ltv_nodes.sensors:main',
        ],
    },
)
