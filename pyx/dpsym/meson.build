# The Python package `dpsym`: pure-Python modules plus one Cython extension
# per stage, built as C++ against the same headers as C++ users get.
py.install_sources('__init__.py', '__init__.pyi', 'py.typed', '_convert.py', '_stub.py', 'demo.py', 'omni_demo.py',
                   '__main__.py', 'cli.py', 'angles.py', 'data.py', 'truth.py', 'figures.py', 'evaluate.py', 'frames.py', 'track.py',
                   'illumination.py', 'localise.py',
                   subdir: 'dpsym')
# dpsym.simulate: the simulator (L2), one module per concern
py.install_sources('simulate/__init__.py', 'simulate/maps.py', 'simulate/camera.py', 'simulate/room.py',
                   'simulate/people.py', 'simulate/lighting.py', 'simulate/simulation.py', 'simulate/scenarios.py',
                   'simulate/routes.py',
                   subdir: 'dpsym/simulate')
install_data('data/catadioptric_sample.jpg', 'data/NOTICE',
             install_dir: py.get_install_dir() / 'dpsym' / 'data', install_tag: 'python-runtime')
py.install_sources(configure_file(output: '_version.py',
                                  configuration: {'VERSION': meson.project_version()},
                                  input: '_version.py.in'),
                   subdir: 'dpsym')

numpy = dependency('numpy')
ext_deps = [dpsym_dep, numpy, py.dependency()]
ext_args = ['-DNPY_NO_DEPRECATED_API=NPY_1_7_API_VERSION']

foreach ext : ['_params', '_symmetry', '_omni', '_signature', '_tracking', '_localisation']
  py.extension_module(ext, ext + '.pyx',
    dependencies: ext_deps, cpp_args: ext_args,
    override_options: ['cython_language=cpp'],
    install: true, subdir: 'dpsym')
endforeach
