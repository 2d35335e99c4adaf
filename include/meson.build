dpsym_inc = include_directories('.')

subdir('dpsym')  # generated version.hpp

install_headers(
  'dpsym/axes.hpp',
  'dpsym/dpsym.hpp',
  'dpsym/frontend.hpp',
  'dpsym/hysteresis.hpp',
  'dpsym/mirror.hpp',
  'dpsym/omni_frontend.hpp',
  'dpsym/panorama.hpp',
  'dpsym/params.hpp',
  'dpsym/pipeline.hpp',
  'dpsym/preprocess.hpp',
  'dpsym/signature.hpp',
  'dpsym/symmetry.hpp',
  'dpsym/detail/axes_impl.hpp',
  'dpsym/detail/dps_kernel.hpp',
  'dpsym/detail/dps_lanes_wide.hpp',
  'dpsym/detail/dps_lockstep.hpp',
  'dpsym/detail/errors.hpp',
  'dpsym/detail/exact_sum.hpp',
  'dpsym/detail/fp.hpp',
  'dpsym/detail/hysteresis_impl.hpp',
  'dpsym/detail/names.hpp',
  'dpsym/detail/omni_frontend_impl.hpp',
  'dpsym/detail/panorama_impl.hpp',
  'dpsym/detail/pipeline_impl.hpp',
  'dpsym/detail/preprocess_impl.hpp',
  'dpsym/detail/storage.hpp',
  'dpsym/detail/symmetry_impl.hpp',
  preserve_path: true)
