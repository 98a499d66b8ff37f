"""ament_python package ltv_tools (layer src/5_tools/): the sources are the repository's
``src/5_tools/ltv_tools/``, reached through the symlink ``ltv_tools -> ../../../src/5_tools/ltv_tools``
next to this file (see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import find_packages, setup

package_name = 'ltv_tools'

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
    description='LTV SIL tools over runs',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
        ],
    },
)
