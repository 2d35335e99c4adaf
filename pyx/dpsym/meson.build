# The Python package `dpsym`: pure-Python modules plus one Cython extension
# per stage, built as C++ against the same headers as C++ users get.
# L0 (bindings: the extensions below, _convert, _stub) and L1 (the library) at the top;
# the simulation, evaluation and command-line layers as subpackages (docs/architecture.md).
py.install_sources('__init__.py', '__init__.pyi', 'py.typed', '__main__.py', '_convert.py', '_stub.py',
                   'angles.py', 'data.py', 'truth.py', 'frames.py', 'bags.py', 'figures.py', 'frontend.py', 'intensity.py',
                   'jobs.py', 'sequence.py', 'track.py', 'localisation.py',
                   subdir: 'dpsym')
py.install_sources('simulate/__init__.py', 'simulate/maps.py', 'simulate/camera.py', 'simulate/room.py',
                   'simulate/people.py', 'simulate/lighting.py', 'simulate/simulation.py', 'simulate/scenarios.py',
                   'simulate/routes.py',
                   subdir: 'dpsym/simulate')
py.install_sources('evaluate/__init__.py', 'evaluate/motion.py', 'evaluate/illumination.py',
                   'evaluate/localisation.py', 'evaluate/recorded.py', 'evaluate/demo.py',
                   subdir: 'dpsym/evaluate')
py.install_sources('cli/__init__.py', 'cli/errors.py', 'cli/progress.py', 'cli/options.py', 'cli/panorama.py',
                   'cli/symmetry.py', 'cli/signature.py', 'cli/track.py', 'cli/evaluate.py', 'cli/demo.py',
                   'cli/map.py', 'cli/omni_demo.py',
                   subdir: 'dpsym/cli')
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
