"""ament_python package ltv_assembly (layer src/2_contract/): the sources are the repository's
``src/2_contract/ltv_assembly/``, reached through the symlink ``ltv_assembly -> ../../../src/2_contract/ltv_assembly``
next to this file (see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import find_packages, setup

package_name = 'ltv_assembly'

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
    description='LTV SIL scenario and block assembly',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
        ],
    },
)
