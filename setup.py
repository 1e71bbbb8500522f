from glob import glob

from setuptools import find_packages, setup

package_name = 'wrist_singularity'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'benchmarks', 'benchmarks.*']),
    package_data={'wrist_singularity.nodes': ['fastdds_profiles.xml'],
                  'wrist_singularity': ['robots/*.urdf']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.rviz')),
        ('share/' + package_name + '/urdf',
         glob('urdf/*.urdf') + glob('wrist_singularity/robots/*.urdf')),
        ('share/' + package_name + '/config/sros2', glob('config/sros2/*.xml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='wrist_singularity maintainers',
    maintainer_email='wrist-singularity@example.com',
    description='Controlled passage of a robot wrist through its singularity.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'command_node = wrist_singularity.nodes.command_node:main',
            'controller_node = wrist_singularity.nodes.controller_node:main',
            'plant_node = wrist_singularity.nodes.plant_node:main',
            'wrist_loop = wrist_singularity.nodes.wrist_loop:main',
            'tip_pose_node = wrist_singularity.nodes.tip_pose_node:main',
            'markers_node = wrist_singularity.nodes.markers_node:main',
            'compare = wrist_singularity.tools.compare:main',
            'report = wrist_singularity.tools.report:main',
            'sweep = wrist_singularity.tools.sweep:main',
            'replay = wrist_singularity.tools.replay:main',
            'urdf = wrist_singularity.tools.urdf:main',
            'random_paths = wrist_singularity.tools.random_paths:main',
            'arm_random_paths = wrist_singularity.tools.arm_random_paths:main',
        ],
    },
)
