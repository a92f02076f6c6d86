// The test VM's libcamera check (tools/vm/README.md): with the udev stand-ins, libcamera's
// enumerator finds vimc's camera and can configure it. The libcamera backend's own tests
// live beside the backend.
#include <gtest/gtest.h>

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>

#include <cstdlib>
#include <memory>

namespace {

TEST(VmLibcamera, FindsAndConfiguresTheVimcCamera)
{
	ASSERT_NE(std::getenv("MOCAPI_VM"), nullptr)
	    << "run this through tools/vm/run.sh (ctest -L vm)";
	libcamera::CameraManager manager;
	ASSERT_EQ(manager.start(), 0);
	std::shared_ptr<libcamera::Camera> camera;
	{
		const auto cameras = manager.cameras();
		ASSERT_FALSE(cameras.empty())
		    << "libcamera found no camera (vimc loaded? udev stand-ins?)";
		camera = cameras.front();
	}
	EXPECT_NE(camera->id().find("vimc"), std::string::npos) << camera->id();
	ASSERT_EQ(camera->acquire(), 0);
	std::unique_ptr<libcamera::CameraConfiguration> config =
	    camera->generateConfiguration({libcamera::StreamRole::VideoRecording});
	ASSERT_NE(config, nullptr);
	ASSERT_NE(config->validate(), libcamera::CameraConfiguration::Invalid);
	EXPECT_EQ(camera->configure(config.get()), 0);
	EXPECT_GT(config->at(0).size.width, 0u);
	camera->release();
	camera.reset();
	manager.stop();
}

} // namespace
