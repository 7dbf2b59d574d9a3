#pragma once
/// @file
/// Visual Point Grounding: cameras, images, raycasters, masks, detectors, Set-of-Marks, prompts and the
/// VPG pipeline (header-only). The HTTP detector (`grounding/http_detector.hpp`) is compiled: link
/// `bimanual::grounding_http` to use it.

#include <bimanual/grounding/camera.hpp>
#include <bimanual/grounding/detector.hpp>
#include <bimanual/grounding/detector_protocol.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/grounding/image_io.hpp>
#include <bimanual/grounding/masks.hpp>
#include <bimanual/grounding/png.hpp>
#include <bimanual/grounding/prompts.hpp>
#include <bimanual/grounding/raycaster.hpp>
#include <bimanual/grounding/set_of_marks.hpp>
#include <bimanual/grounding/vpg.hpp>
