from glob import glob

from setuptools import find_packages, setup

package_name = 'agas_tools'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AGAS maintainers',
    maintainer_email='maintainers@agas.invalid',
    description='The agas command-line tool, drop launcher and bag nodes',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'agas = agas_tools.cli:main',
            'bag_recorder = agas_tools.bag_recorder:main',
            'bag_player = agas_tools.bag_player:main',
            'foxglove_bridge = agas_tools.foxglove_bridge:main',
        ],
    },
)
