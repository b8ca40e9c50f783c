// A shared object that loads but exports no controller entry point.
extern "C" __attribute__((visibility("default"))) int jointd_test_not_a_controller(void) {
  return 42;
}
