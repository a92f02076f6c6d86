# GPIO: the status LED and button logic on a fake clock, the board files' [gpio.ROLE]
# sections, and hal GPIO where no chip exists (the fake chip and the errors).
mocapi_add_test(gpio_logic SOURCES test_indicators.cpp test_board_gpio.cpp LIBS mocapi_fw LABELS firmware)
mocapi_add_test(gpio_hal_host SOURCES test_gpio_host.cpp LIBS mocapi_hal LABELS hal)
target_compile_definitions(gpio_hal_host PRIVATE MOCAPI_GPIOD_API=${MOCAPI_GPIOD_API})

# The same against the kernel's gpio-sim driver in the test VM (tools/vm/README.md): lines found
# by name on the chip the VM names, the LED pattern read back from the simulator, button
# presses made through the simulator's pulls and classified through hal input.
add_executable(gpio_vm test_gpio_vm.cpp)
target_link_libraries(gpio_vm PRIVATE mocapi_fw mocapi_test_support GTest::gtest GTest::gtest_main mocapi_warnings)
target_compile_definitions(gpio_vm PRIVATE MOCAPI_GPIOD_API=${MOCAPI_GPIOD_API})
if(COMMAND mocapi_add_vm_test)
  mocapi_add_vm_test(gpio_vm COMMAND gpio_vm SETUP gpio-sim LABELS hal TIMEOUT 240)
endif()
