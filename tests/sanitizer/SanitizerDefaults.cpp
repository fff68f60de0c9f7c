// Linked into the test programs of a WEFT_SANITIZE=ON build: the sanitizers read these defaults at
// start-up, so the tests need no environment variables.

extern "C" const char* __ubsan_default_options() {
  return "print_stacktrace=1:halt_on_error=1";
}

// Third-party leaks. OIIO 2.4's PNG reader copies an error string, then libpng longjmps past its
// destructor on a truncated file (ImageIO.TruncatedFilesAreRejected). With exact stacks
// (ASAN_OPTIONS=fast_unwind_on_malloc=0) the first line matches it; with the default fast
// unwinding, which is ten times quicker to start a program linking LibTorch, the stack ends in
// libstdc++ (built without frame pointers) at the string's assignment, which the second matches.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:OpenImageIO_v2_4::PNGInput::PngReadCallback\n"
         "leak:std::__cxx11::basic_string<char, std::char_traits<char>, std::allocator<char> "
         ">::_M_assign\n";
}
