// hal GPIO on a machine without GPIO chips (the development machine, CI): the fake chip, and
// the errors for a chip that is not there or a build without libgpiod.
#include <gtest/gtest.h>

#include <poll.h>

#include <string>

#include "hal/gpio.hpp"

using namespace mocapi::hal;

TEST(GpioHost, FakeChipLines)
{
	std::string err;
	auto out = openGpioOutput({kFakeGpioChip, "status-led"}, &err);
	ASSERT_TRUE(out) << err;
	EXPECT_TRUE(out->set(true, &err));
	EXPECT_TRUE(out->set(false, &err));
	auto in = openGpioInput({kFakeGpioChip, "button", true, GpioLineSpec::Bias::kPullUp}, &err);
	ASSERT_TRUE(in) << err;
	EXPECT_EQ(in->pollFd(), -1);
	GpioEdge e;
	EXPECT_FALSE(in->readEdge(&e, &err));
	EXPECT_EQ(err, "");
	bool active = true;
	EXPECT_TRUE(in->value(&active, &err));
	EXPECT_FALSE(active);
}

TEST(GpioHost, MissingChipIsAClearError)
{
	std::string err;
	EXPECT_FALSE(openGpioOutput({"no-such-chip", "GPIO17"}, &err));
	EXPECT_NE(err.find("GPIO line 'GPIO17' on chip 'no-such-chip'"), std::string::npos) << err;
#if MOCAPI_GPIOD_API == 0
	EXPECT_NE(err.find("built without libgpiod"), std::string::npos) << err;
#else
	EXPECT_NE(err.find("no GPIO chip named or labelled 'no-such-chip'"), std::string::npos)
	    << err;
#endif
	err.clear();
	EXPECT_FALSE(openGpioInput({"no-such-chip", "GPIO27"}, &err));
	EXPECT_NE(err.find("GPIO line 'GPIO27' on chip 'no-such-chip'"), std::string::npos) << err;
}

TEST(GpioHost, SpecWithoutNamesIsRefused)
{
	std::string err;
	EXPECT_FALSE(openGpioOutput({"", "GPIO17"}, &err));
	EXPECT_NE(err.find("must both be named"), std::string::npos) << err;
	EXPECT_FALSE(openGpioInput({"fake", ""}, &err));
	EXPECT_NE(err.find("must both be named"), std::string::npos) << err;
}

TEST(GpioHost, BackendMatchesTheBuild)
{
	const std::string b = gpioBackend();
#if MOCAPI_GPIOD_API == 1
	EXPECT_EQ(b, "libgpiod 1.x");
#elif MOCAPI_GPIOD_API == 2
	EXPECT_EQ(b, "libgpiod 2.x");
#else
	EXPECT_NE(b.find("without libgpiod"), std::string::npos);
#endif
}
