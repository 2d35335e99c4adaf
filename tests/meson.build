# C++ unit tests (GoogleTest), one executable per stage; run by `meson test`.
cpp = meson.get_compiler('cpp')

# The plain-loop references implement the numeric contract literally (every
# product rounded, then added), so the test programs are compiled with
# contraction off; GCC would fuse a*b + c by default on aarch64.
# test_fp_contract checks the library's side of that with contraction on.
test_args = cpp.get_supported_arguments('-ffp-contract=off')

foreach t : ['params', 'hardening', 'ranges', 'map_files', 'stop', 'symmetry', 'kernels', 'costs', 'mirror', 'panorama', 'preprocess', 'omni_frontend', 'frontend_pipeline', 'axes', 'hysteresis', 'signature', 'pipeline', 'tracking', 'localisation', 'sequence', 'decision', 'intensity', 'motion_decision']
  test(t, executable('test_' + t, 'cpp/test_' + t + '.cpp', dependencies: [dpsym_dep, gtest],
                     cpp_args: test_args),
       protocol: 'gtest', timeout: 300)
endforeach
# The DPS conformance suite again with the scalar reference kernel forced
# (by default the fastest kernel that applies runs).
test('symmetry_scalar', executable('test_symmetry_scalar', 'cpp/test_symmetry.cpp', dependencies: [dpsym_dep, gtest],
                                   cpp_args: test_args),
     env: {'DPSYM_KERNEL': 'scalar'}, protocol: 'gtest', timeout: 300)
# cv::omnidir (opencv_contrib ccalib) as the reference of the panorama tables:
# a test-only dependency, from pkg-config opencv4 (all modules).
test('omnidir', executable('test_omnidir', 'cpp/test_omnidir.cpp',
                           dependencies: [dpsym_dep, gtest, dependency('opencv4')], cpp_args: test_args),
     protocol: 'gtest', timeout: 300)

# The DPS kernel compiled with fused multiply-add allowed (as a consumer's
# -march=native build on x86_64, or GCC's default on aarch64) against the
# reference compiled without. On x86_64 that needs an FMA CPU: checked here,
# since the test runs on the machine that builds it. -O2 even in the sanitizer
# build: GCC fuses only from -O2 on.
fused_args = []
if cpp.get_id() in ['gcc', 'clang']
  if host_machine.cpu_family() == 'aarch64'
    fused_args = ['-O2', '-ffp-contract=fast']
  elif host_machine.cpu_family() == 'x86_64' and meson.can_run_host_binaries() and cpp.has_argument('-mfma')
    has_fma = cpp.run('int main() { __builtin_cpu_init(); return __builtin_cpu_supports("fma") ? 0 : 1; }',
                      name: 'CPU has FMA')
    if has_fma.returncode() == 0
      fused_args = ['-O2', '-mfma', '-ffp-contract=fast']
    endif
  endif
endif
if fused_args.length() > 0
  uncontracted = static_library('reference_uncontracted', 'cpp/reference_uncontracted.cpp',
                                dependencies: [dpsym_dep], cpp_args: test_args)
  test('fp_contract', executable('test_fp_contract', 'cpp/test_fp_contract.cpp',
                                 dependencies: [dpsym_dep, gtest], link_with: uncontracted,
                                 cpp_args: fused_args),
       protocol: 'gtest', timeout: 300)
else
  message('test fp_contract not built: no fused multiply-add on this machine')
endif

# The fuzzing seed corpora (fuzz/corpus: every crash found is kept there)
# replayed through the harnesses under every DPS kernel of this CPU, GCC's
# AVX2 / AVX-512 ones included, which the clang builds of `make fuzz` lack;
# in the sanitizer build too. fuzz_symmetry also checks each kernel against
# the scalar reference, bit for bit.
foreach h : ['symmetry', 'stages', 'params', 'map']
  test('fuzz_corpus_' + h,
       executable('replay_' + h, '../fuzz/fuzz_' + h + '.cpp', '../fuzz/replay.cpp', dependencies: [dpsym_dep]),
       args: [meson.project_source_root() / 'fuzz' / 'corpus' / h], timeout: 300)
endforeach
