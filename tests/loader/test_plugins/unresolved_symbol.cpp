// A shared object that needs a symbol nothing provides, so dlopen with RTLD_NOW refuses it.
extern "C" int jointd_test_symbol_nowhere(void);

extern "C" __attribute__((visibility("default"))) int jointd_test_calls_nowhere(void) {
  return jointd_test_symbol_nowhere();
}
