// Linked into the test programs of a WEFT_SANITIZE=ON build: the sanitizers read these defaults at
// start-up, so the tests need no environment variables.

// Full stacks on malloc, so that the suppressions below can match frames inside libraries.
extern "C" const char* __asan_default_options() {
  return "fast_unwind_on_malloc=0";
}

extern "C" const char* __ubsan_default_options() {
  return "print_stacktrace=1:halt_on_error=1";
}

// Third-party leaks. OIIO 2.4's PNG reader copies an error string, then libpng longjmps past its
// destructor on a truncated file (ImageIO.TruncatedFilesAreRejected).
extern "C" const char* __lsan_default_suppressions() {
  return "leak:OpenImageIO_v2_4::PNGInput::PngReadCallback\n";
}
