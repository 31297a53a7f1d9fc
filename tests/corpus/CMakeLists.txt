# The generated validation corpus for ball detection (its own ray tracer; JPEG through OpenCV).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(sphmap_crop_corpus STATIC crop_corpus.cpp)
target_link_libraries(sphmap_crop_corpus PUBLIC sphmap PRIVATE ${OpenCV_LIBS})
target_include_directories(sphmap_crop_corpus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${OpenCV_INCLUDE_DIRS})
