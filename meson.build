project('dpsym', 'cpp',
  version: '0.1.0',
  license: 'Apache-2.0',
  meson_version: '>= 1.11.0',
  default_options: ['cpp_std=c++17', 'warning_level=3', 'buildtype=release', 'b_ndebug=if-release',
                    'pkgconfig.relocatable=true'])

# The library is header-only over OpenCV core, imgproc and video (the tracker:
# cv::KalmanFilter), Debian libopencv-dev.
opencv = dependency('opencv4', version: '>= 4.5')
# std::async: the fused detector makes its intensity image beside the DPS
threads = dependency('threads')

ver = meson.project_version().split('.')
version_conf = configuration_data({'VERSION': meson.project_version(),
                                   'MAJOR': ver[0], 'MINOR': ver[1], 'PATCH': ver[2]})

subdir('include')

# What dpsym's own programs, tests and Python module build with: the
# run-time dispatched AVX2 / AVX-512 DPS kernels (x86_64, GCC; see
# detail/dps_lanes_wide.hpp). Installed consumers get the 128-bit kernel
# unless they define DPSYM_WIDE_KERNELS themselves.
dpsym_build_args = ['-DDPSYM_WIDE_KERNELS'] + meson.get_compiler('cpp').get_supported_arguments('-Wno-psabi')
dpsym_dep = declare_dependency(include_directories: dpsym_inc, dependencies: [opencv, threads],
                               sources: version_hpp, compile_args: dpsym_build_args)
meson.override_dependency('dpsym', dpsym_dep)

# pkg-config file and a relocatable CMake package (find_package(dpsym)),
# installed under the 'devel' tag so the Python wheel leaves them out.
pkg = import('pkgconfig')
pkg.generate(name: 'dpsym', filebase: 'dpsym',
  description: 'Quantitative bilateral symmetry (DPS) and symmetry signatures over OpenCV',
  requires: ['opencv4'], extra_cflags: ['-pthread'], libraries: ['-pthread'],
  install_dir: get_option('datadir') / 'pkgconfig')

cmake = import('cmake')
cmake_dir = get_option('datadir') / 'cmake' / 'dpsym'
cmake.write_basic_package_version_file(name: 'dpsym', version: meson.project_version(),
  compatibility: 'SameMajorVersion', arch_independent: true, install_dir: cmake_dir)
cmake_conf = configuration_data()
cmake_conf.set('INCLUDE_INSTALL_DIR', get_option('includedir'))
cmake.configure_package_config_file(name: 'dpsym', input: 'cmake/dpsymConfig.cmake.in',
  configuration: cmake_conf, install_dir: cmake_dir)

if get_option('programs')
  subdir('src')
endif

gtest = dependency('gtest', main: true, required: get_option('tests'))
if gtest.found()
  subdir('tests')
endif

py = import('python').find_installation(pure: false, required: get_option('python'))
if py.found()
  subdir('pyx')
endif
