from glob import glob

from setuptools import find_packages, setup

package_name = 'agas_guidance'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['data/*.yaml', 'data/scenarios/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AGAS maintainers',
    maintainer_email='maintainers@agas.invalid',
    description='AGAS guidance, navigation and batch engine',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'guidance_node = agas_guidance.nodes.guidance_node:main',
            'viz_node = agas_guidance.nodes.viz_node:main',
        ],
    },
)
