"""ament_python package ltv_msgs_py (layer src/2_contract/): the sources are the repository's
``src/2_contract/ltv_msgs_py/``, reached through the symlink ``ltv_msgs_py -> ../../../src/2_contract/ltv_msgs_py``
next to this file (see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import find_packages, setup

package_name = 'ltv_msgs_py'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=[package_name, package_name + '.*']),
    package_data={package_name: ['*.xml']},  # fastdds_localhost.xml
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='LTV SIL team',
    maintainer_email='ltv-sil@example.com',
    description='LTV SIL interface contract',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
        ],
    },
)
