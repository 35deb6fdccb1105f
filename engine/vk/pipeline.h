#pragma once
// ComputePipeline: one embedded SPIR-V compute shader with its descriptor-set layout (set 0,
// binding i = bindings[i]; named() builds that list from the binding constants of a shader's
// interface header), push-constant range and specialization constants. It owns a descriptor
// pool; sets made with makeSet() live as long as the pipeline and are never rewritten (a set a
// pending submission uses must not change: a pass that replaces a buffer makes a new set). A texel-buffer binding
// (VK_DESCRIPTOR_TYPE_UNIFORM/STORAGE_TEXEL_BUFFER) gets a view of the whole buffer (R32_UINT unless
// setTexelFormat says otherwise), owned
// by the pipeline (the buffer needs the matching usage bit and at most maxTexelBufferElements texels).
//
// The compiled part (ComputeProgram: shader module, layouts, VkPipeline) is shared through the
// Context by every ComputePipeline with the same shader, bindings, push size and specialization:
// on lavapipe each vkCreateComputePipelines translates and optimizes the module (20–130 ms for a
// pptbf.comp variant even when Mesa's disk cache hits), and a synthesis makes a PPTBF pass per
// pyramid level. The module given to the driver is the embedded one specialized on the host
// (spirv_specialize.h: the constants frozen, dead code removed), ≈ 2–10× less work for lavapipe.
#include <vulkan/vulkan.h>

#include <atomic>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace spt::vk {

class Context;
class Buffer;

// Immutable once made; destroyed with its last owner (the Context's program map or a pipeline).
class ComputeProgram {
 public:
  ComputeProgram(Context& ctx, std::string_view shaderName, const std::vector<VkDescriptorType>& bindings,
                 uint32_t pushConstantBytes, const std::vector<uint32_t>& specConstants);
  ~ComputeProgram();
  ComputeProgram(const ComputeProgram&) = delete;
  ComputeProgram& operator=(const ComputeProgram&) = delete;

  VkShaderModule module = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  double createMs = 0;  // time its SPIR-V specialization (spirv_specialize.h) and vkCreateComputePipelines took
  // Set by the first dispatch (Context::programIsWarm remembers it for later processes).
  mutable std::atomic<bool> dispatched{false};

 private:
  void destroy();
  VkDevice device_;
};

// Positional lists from (binding, value) pairs: every binding 0..n−1 exactly once (else logic_error).
std::vector<VkDescriptorType> named(std::initializer_list<std::pair<int, VkDescriptorType>> bindings);
std::vector<const Buffer*> named(std::initializer_list<std::pair<int, const Buffer*>> buffers);

class ComputePipeline {
 public:
  // The Context's program key of a pipeline (shader and its SPIR-V hash, bindings, push size,
  // specialization), e.g. to ask Context::programIsWarm before making it.
  static std::string programKey(std::string_view shaderName, const std::vector<VkDescriptorType>& bindings,
                                uint32_t pushConstantBytes, const std::vector<uint32_t>& specConstants);

  // specConstants[i] is the 4-byte value of constant_id = i (int, uint or float bits).
  ComputePipeline(Context& ctx, std::string_view shaderName,
                  std::vector<VkDescriptorType> bindings, uint32_t pushConstantBytes = 0,
                  std::vector<uint32_t> specConstants = {});
  ~ComputePipeline();
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;

  // The view format of texel-buffer binding `binding` in the sets made from now on (default
  // VK_FORMAT_R32_UINT), e.g. R32G32B32A32_UINT to fetch 4 words in one texelFetch.
  void setTexelFormat(uint32_t binding, VkFormat format);

  // A new descriptor set with binding i -> buffers[i] (whole buffer).
  VkDescriptorSet makeSet(const std::vector<const Buffer*>& buffers);

  // Binds the pipeline and set, pushes `push` (pushConstantBytes of it) and dispatches.
  void dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t groupsX,
                uint32_t groupsY = 1, uint32_t groupsZ = 1) const;

  // The same, with the group counts read from `args` at `offset` (VkDispatchIndirectCommand).
  void dispatchIndirect(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, const Buffer& args,
                        VkDeviceSize offset = 0) const;

  VkPipeline handle() const { return program_->pipeline; }
  VkPipelineLayout layout() const { return program_->layout; }
  const std::string& name() const { return name_; }
  const std::string& programKey() const { return key_; }
  // Time vkCreateComputePipelines took for this pipeline; 0 when its program was already compiled.
  double createMs() const { return createMs_; }

 private:
  void destroy();
  void writeSet(VkDescriptorSet set, const std::vector<const Buffer*>& buffers);
  VkDevice device_;
  std::string name_, key_;
  std::vector<VkDescriptorType> bindings_;
  std::vector<VkFormat> texelFormats_;
  uint32_t pushBytes_;
  std::shared_ptr<const ComputeProgram> program_;
  std::vector<VkDescriptorPool> pools_;
  std::vector<std::pair<VkDescriptorSet, VkBufferView>> views_;  // texel-buffer views, per set
  uint32_t setsInPool_ = 0;
  double createMs_ = 0;
};

// Group count covering n items with groups of `local` items.
inline uint32_t groupsFor(uint32_t n, uint32_t local) { return (n + local - 1) / local; }

}  // namespace spt::vk
