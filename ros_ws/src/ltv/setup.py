"""ament_python package ltv (layer src/6_app/): the sources are the repository's
``src/6_app/ltv/``, reached through the symlink ``ltv -> ../../../src/6_app/ltv``
next to this file (see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import find_packages, setup

package_name = 'ltv'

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
    description='LTV SIL API and command line',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
            'ltv = ltv.cli:main',
        ],
    },
)
