# C++ programs built on the headers. Installed with the 'cpp-tools' tag, so
# the Python wheel (runtime tags only) does not carry them.
dpsym_symmetry = executable('dpsym-symmetry', 'dpsym_symmetry.cpp',
  dependencies: dpsym_dep, install: true, install_tag: 'cpp-tools')
# dpsym-track reads videos and cameras (videoio, imgcodecs). Debian's opencv4
# pkg-config brings every module; it is listed here so the program keeps them
# should dpsym_dep ever narrow to core + imgproc.
dpsym_track = executable('dpsym-track', 'dpsym_track.cpp',
  dependencies: [dpsym_dep, opencv], install: true, install_tag: 'cpp-tools')
