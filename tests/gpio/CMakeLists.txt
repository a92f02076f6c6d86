# GPIO: the status LED and button logic on a fake clock, the board files' [gpio.ROLE]
# sections, and hal GPIO where no chip exists (the fake chip and the errors).
mocapi_add_test(gpio_logic SOURCES test_indicators.cpp test_board_gpio.cpp LIBS mocapi_fw LABELS firmware)
mocapi_add_test(gpio_hal_host SOURCES test_gpio_host.cpp LIBS mocapi_hal LABELS hal)
target_compile_definitions(gpio_hal_host PRIVATE MOCAPI_GPIOD_API=${MOCAPI_GPIOD_API})
