from glob import glob

from setuptools import setup

package_name = 'agas_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=[],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.yaml')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AGAS maintainers',
    maintainer_email='maintainers@agas.invalid',
    description='Launch files of the AGAS drop graph',
    license='Apache-2.0',
)
