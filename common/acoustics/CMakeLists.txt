shoal_cc_library(NAME acoustics SRCS chirp.cc band_plan.cc listener.cc render.cc
  DEPS shoal::base shoal::sim PkgConfig::FFTW)

shoal_cc_test(NAME acoustics_test
  SRCS test/acoustics_test.cc
  DEPS shoal::acoustics)

# The acoustic rendering mode inside formations: needs the world, formations and controllers.
shoal_cc_test(NAME acoustic_world_test
  SRCS test/acoustic_world_test.cc
  DEPS shoal::acoustics shoal::formation shoal::control)
