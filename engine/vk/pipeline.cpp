#include "engine/vk/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <span>
#include <stdexcept>

#include "engine/vk/buffer.h"
#include "engine/vk/check.h"
#include "engine/vk/context.h"
#include "engine/vk/spirv_specialize.h"
#include "shaders/spirv_registry.h"

namespace spt::vk {
namespace {
constexpr uint32_t kSetsPerPool = 32;
}

ComputeProgram::ComputeProgram(Context& ctx, std::string_view shaderName,
                               const std::vector<VkDescriptorType>& bindings, uint32_t pushConstantBytes,
                               const std::vector<uint32_t>& specConstants)
    : device_(ctx.device()) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const auto embedded = shaders::spirv(shaderName);
    std::vector<uint32_t> specialized;
    if (spirvSpecializationEnabled())
      specialized = specializedSpirv(ctx.cacheDir(), std::string(shaderName), embedded, specConstants).words;
    const std::span<const uint32_t> words = specialized.empty() ? embedded : std::span<const uint32_t>(specialized);
    VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    mi.codeSize = words.size() * sizeof(uint32_t);
    mi.pCode = words.data();
    check(vkCreateShaderModule(device_, &mi, nullptr, &module), "vkCreateShaderModule");

    std::vector<VkDescriptorSetLayoutBinding> lb(bindings.size());
    for (size_t i = 0; i < bindings.size(); ++i) {
      lb[i].binding = uint32_t(i);
      lb[i].descriptorType = bindings[i];
      lb[i].descriptorCount = 1;
      lb[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = uint32_t(lb.size());
    li.pBindings = lb.data();
    check(vkCreateDescriptorSetLayout(device_, &li, nullptr, &setLayout), "vkCreateDescriptorSetLayout");

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushConstantBytes};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &setLayout;
    pl.pushConstantRangeCount = pushConstantBytes ? 1 : 0;
    pl.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(device_, &pl, nullptr, &layout), "vkCreatePipelineLayout");

    std::vector<VkSpecializationMapEntry> entries(specConstants.size());
    for (size_t i = 0; i < entries.size(); ++i)
      entries[i] = {uint32_t(i), uint32_t(i * sizeof(uint32_t)), sizeof(uint32_t)};
    VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(),
                              specConstants.size() * sizeof(uint32_t), specConstants.data()};

    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    // Specialized SPIR-V has its constants frozen already (no SpecId left: the map is unused).
    ci.stage.pSpecializationInfo = specConstants.empty() || !specialized.empty() ? nullptr : &spec;
    ci.layout = layout;
    check(vkCreateComputePipelines(device_, ctx.pipelineCache(), 1, &ci, nullptr, &pipeline),
          ("vkCreateComputePipelines(" + std::string(shaderName) + ")").c_str());
    createMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  } catch (...) {
    destroy();
    throw;
  }
}

ComputeProgram::~ComputeProgram() { destroy(); }

void ComputeProgram::destroy() {
  if (pipeline) vkDestroyPipeline(device_, pipeline, nullptr);
  if (layout) vkDestroyPipelineLayout(device_, layout, nullptr);
  if (setLayout) vkDestroyDescriptorSetLayout(device_, setLayout, nullptr);
  if (module) vkDestroyShaderModule(device_, module, nullptr);
  pipeline = VK_NULL_HANDLE;
  layout = VK_NULL_HANDLE;
  setLayout = VK_NULL_HANDLE;
  module = VK_NULL_HANDLE;
}

namespace {
// FNV-1a 64 of a shader's SPIR-V, once per shader.
std::string spirvHash(std::string_view name) {
  static std::mutex mutex;
  static std::map<std::string, std::string, std::less<>> hashes;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = hashes.find(name);
  if (it != hashes.end()) return it->second;
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint32_t w : shaders::spirv(name))
    for (int b = 0; b < 4; ++b) h = (h ^ ((w >> (8 * b)) & 0xFF)) * 0x100000001b3ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return hashes.emplace(std::string(name), buf).first->second;
}
}  // namespace

std::vector<VkDescriptorType> named(std::initializer_list<std::pair<int, VkDescriptorType>> bindings) {
  std::vector<VkDescriptorType> out(bindings.size(), VK_DESCRIPTOR_TYPE_MAX_ENUM);
  for (const auto& [index, type] : bindings) {
    if (index < 0 || size_t(index) >= out.size() || out[size_t(index)] != VK_DESCRIPTOR_TYPE_MAX_ENUM)
      throw std::logic_error("vk::named: bindings must be 0..n-1, each once");
    out[size_t(index)] = type;
  }
  return out;
}

std::vector<const Buffer*> named(std::initializer_list<std::pair<int, const Buffer*>> buffers) {
  std::vector<const Buffer*> out(buffers.size(), nullptr);
  std::vector<bool> seen(buffers.size(), false);
  for (const auto& [index, buffer] : buffers) {
    if (index < 0 || size_t(index) >= out.size() || seen[size_t(index)])
      throw std::logic_error("vk::named: bindings must be 0..n-1, each once");
    seen[size_t(index)] = true;
    out[size_t(index)] = buffer;
  }
  return out;
}

// The program map's key: everything that goes into the compiled pipeline.
std::string ComputePipeline::programKey(std::string_view name, const std::vector<VkDescriptorType>& bindings,
                                        uint32_t push, const std::vector<uint32_t>& spec) {
  std::string k(name);
  k += "#" + spirvHash(name) + "|b";
  for (VkDescriptorType t : bindings) k += "," + std::to_string(int(t));
  k += "|p" + std::to_string(push) + "|s";
  for (uint32_t v : spec) k += "," + std::to_string(v);
  if (spirvSpecializationEnabled()) k += "|frozen";  // another module for the driver
  return k;
}

ComputePipeline::ComputePipeline(Context& ctx, std::string_view shaderName,
                                 std::vector<VkDescriptorType> bindings,
                                 uint32_t pushConstantBytes, std::vector<uint32_t> specConstants)
    : device_(ctx.device()), name_(shaderName), bindings_(std::move(bindings)),
      texelFormats_(bindings_.size(), VK_FORMAT_R32_UINT), pushBytes_(pushConstantBytes) {
  bool made = false;
  key_ = programKey(name_, bindings_, pushBytes_, specConstants);
  program_ = ctx.program(key_, [&] {
    made = true;
    return std::make_shared<const ComputeProgram>(ctx, name_, bindings_, pushBytes_, specConstants);
  });
  createMs_ = made ? program_->createMs : 0.0;
}

ComputePipeline::~ComputePipeline() { destroy(); }

void ComputePipeline::destroy() {
  for (const auto& [set, view] : views_) vkDestroyBufferView(device_, view, nullptr);
  views_.clear();
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(device_, p, nullptr);
  pools_.clear();
  program_.reset();
}

void ComputePipeline::setTexelFormat(uint32_t binding, VkFormat format) {
  if (binding >= bindings_.size() || (bindings_[binding] != VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER &&
                                      bindings_[binding] != VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER))
    throw std::logic_error(name_ + ": binding " + std::to_string(binding) + " is not a texel buffer");
  texelFormats_[binding] = format;
}

VkDescriptorSet ComputePipeline::makeSet(const std::vector<const Buffer*>& buffers) {
  if (pools_.empty() || setsInPool_ == kSetsPerPool) {
    std::vector<VkDescriptorPoolSize> sizes;
    for (VkDescriptorType t : bindings_) {
      auto it = std::find_if(sizes.begin(), sizes.end(), [t](const VkDescriptorPoolSize& s) { return s.type == t; });
      if (it == sizes.end()) sizes.push_back({t, kSetsPerPool});
      else it->descriptorCount += kSetsPerPool;
    }
    if (sizes.empty()) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1});
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = kSetsPerPool;
    pi.poolSizeCount = uint32_t(sizes.size());
    pi.pPoolSizes = sizes.data();
    VkDescriptorPool pool;
    check(vkCreateDescriptorPool(device_, &pi, nullptr, &pool), "vkCreateDescriptorPool");
    pools_.push_back(pool);
    setsInPool_ = 0;
  }
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pools_.back();
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &program_->setLayout;
  VkDescriptorSet set;
  check(vkAllocateDescriptorSets(device_, &ai, &set), "vkAllocateDescriptorSets");
  ++setsInPool_;
  writeSet(set, buffers);
  return set;
}

void ComputePipeline::writeSet(VkDescriptorSet set, const std::vector<const Buffer*>& buffers) {
  if (buffers.size() != bindings_.size())
    throw std::logic_error(name_ + ": descriptor set needs " + std::to_string(bindings_.size()) +
                           " buffers, got " + std::to_string(buffers.size()));
  std::vector<VkDescriptorBufferInfo> infos(buffers.size());
  std::vector<VkBufferView> views(buffers.size(), VK_NULL_HANDLE);
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  for (size_t i = 0; i < buffers.size(); ++i)
    if (!buffers[i] || !buffers[i]->valid())
      throw std::logic_error(name_ + ": binding " + std::to_string(i) + " has no buffer");
  try {
    for (size_t i = 0; i < buffers.size(); ++i) {
      writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[i].dstSet = set;
      writes[i].dstBinding = uint32_t(i);
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = bindings_[i];
      if (bindings_[i] == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER ||
          bindings_[i] == VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER) {
        VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
        vi.buffer = buffers[i]->handle();
        vi.format = texelFormats_[i];
        vi.range = VK_WHOLE_SIZE;
        check(vkCreateBufferView(device_, &vi, nullptr, &views[i]), "vkCreateBufferView");
        writes[i].pTexelBufferView = &views[i];
      } else {
        infos[i] = {buffers[i]->handle(), 0, VK_WHOLE_SIZE};
        writes[i].pBufferInfo = &infos[i];
      }
    }
  } catch (...) {
    for (VkBufferView v : views)
      if (v) vkDestroyBufferView(device_, v, nullptr);
    throw;
  }
  vkUpdateDescriptorSets(device_, uint32_t(writes.size()), writes.data(), 0, nullptr);
  for (VkBufferView v : views)
    if (v) views_.push_back({set, v});
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push,
                               uint32_t gx, uint32_t gy, uint32_t gz) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, program_->pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, program_->layout, 0, 1, &set, 0, nullptr);
  if (pushBytes_ && push)
    vkCmdPushConstants(cmd, program_->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes_, push);
  vkCmdDispatch(cmd, gx, gy, gz);
  program_->dispatched.store(true, std::memory_order_relaxed);
}

void ComputePipeline::dispatchIndirect(VkCommandBuffer cmd, VkDescriptorSet set, const void* push,
                                       const Buffer& args, VkDeviceSize offset) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, program_->pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, program_->layout, 0, 1, &set, 0, nullptr);
  if (pushBytes_ && push)
    vkCmdPushConstants(cmd, program_->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes_, push);
  vkCmdDispatchIndirect(cmd, args.handle(), offset);
  program_->dispatched.store(true, std::memory_order_relaxed);
}

}  // namespace spt::vk
