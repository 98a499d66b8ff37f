"""ament_python package ltv_gnc: the sources are the repository's top-level ``ltv_gnc/``
folder, reached through the symlink ``ltv_gnc -> ../../../ltv_gnc`` next to this file
(see ros_ws/README.md: no copy of the sources lives in the workspace)."""
from setuptools import setup

package_name = 'ltv_gnc'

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
    description='LTV SIL built-in GNC node',
    license='TODO: License declaration',
    entry_points={
        'console_scripts': [
            'gnc = ltv_nodes.gnc:main',
        ],
    },
)
