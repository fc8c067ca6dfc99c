shoal_cc_library(NAME acoustics SRCS chirp.cc band_plan.cc listener.cc
  DEPS shoal::base PkgConfig::FFTW)

shoal_cc_test(NAME acoustics_test
  SRCS test/acoustics_test.cc
  DEPS shoal::acoustics)
