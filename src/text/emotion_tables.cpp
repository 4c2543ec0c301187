// The project's own emotion lexicons (categories; valence comes from VADER for English) and the
// modifier word lists of the intention tagger, English and Mandarin.
#include "tables.hpp"

namespace orate::text::detail {

namespace {

using T = IntentionTag;

constexpr EmotionEntry kEnglish[] = {
    // happiness
    {"happy", T::happiness}, {"happier", T::happiness}, {"happiest", T::happiness},
    {"happily", T::happiness}, {"happiness", T::happiness}, {"glad", T::happiness},
    {"joy", T::happiness}, {"joyful", T::happiness}, {"delighted", T::happiness},
    {"delight", T::happiness}, {"delightful", T::happiness}, {"cheerful", T::happiness},
    {"pleased", T::happiness}, {"love", T::happiness}, {"loved", T::happiness},
    {"loves", T::happiness}, {"lovely", T::happiness}, {"wonderful", T::happiness},
    {"great", T::happiness, 0.8f}, {"awesome", T::happiness}, {"fantastic", T::happiness},
    {"excellent", T::happiness}, {"amazing", T::happiness, 0.8f}, {"brilliant", T::happiness},
    {"excited", T::happiness}, {"exciting", T::happiness}, {"thrilled", T::happiness},
    {"enjoy", T::happiness}, {"enjoyed", T::happiness}, {"fun", T::happiness},
    {"smile", T::happiness}, {"smiling", T::happiness}, {"laugh", T::happiness},
    {"laughing", T::happiness}, {"proud", T::happiness}, {"celebrate", T::happiness},
    {"congratulations", T::happiness}, {"yay", T::happiness}, {"hooray", T::happiness},
    {"beautiful", T::happiness, 0.8f}, {"perfect", T::happiness, 0.8f}, {"good", T::happiness, 0.6f},
    {"nice", T::happiness, 0.6f}, {"like", T::happiness, 0.3f}, {"best", T::happiness, 0.6f},
    {"grateful", T::happiness, 0.6f}, {"thankful", T::happiness, 0.6f}, {"thanks", T::happiness, 0.4f},
    {"thank", T::happiness, 0.4f}, {"ecstatic", T::happiness}, {"content", T::happiness, 0.6f},
    {"relieved", T::happiness, 0.8f}, {"blessed", T::happiness}, {"cheers", T::happiness, 0.4f},
    {"win", T::happiness, 0.7f}, {"won", T::happiness, 0.7f}, {"hope", T::happiness, 0.5f},
    {"adore", T::happiness}, {"can't wait", T::happiness, 0.8f}, {"cannot wait", T::happiness, 0.8f},
    {"appreciate", T::happiness, 0.5f}, {"appreciated", T::happiness, 0.5f}, {"fabulous", T::happiness}, {"terrific", T::happiness},
    {"superb", T::happiness}, {"marvelous", T::happiness}, {"glorious", T::happiness},
    // sadness
    {"sad", T::sadness}, {"sadly", T::sadness}, {"sadness", T::sadness}, {"unhappy", T::sadness},
    {"sorry", T::sadness, 0.8f}, {"cry", T::sadness}, {"cried", T::sadness},
    {"crying", T::sadness}, {"tears", T::sadness}, {"miss", T::sadness, 0.7f},
    {"missed", T::sadness, 0.5f}, {"lonely", T::sadness}, {"alone", T::sadness, 0.6f},
    {"depressed", T::sadness}, {"depressing", T::sadness}, {"miserable", T::sadness},
    {"heartbroken", T::sadness}, {"grief", T::sadness}, {"grieve", T::sadness},
    {"mourn", T::sadness}, {"disappointed", T::sadness}, {"disappointing", T::sadness},
    {"unfortunately", T::sadness, 0.7f}, {"regret", T::sadness}, {"hurt", T::sadness, 0.8f},
    {"pain", T::sadness, 0.8f}, {"painful", T::sadness, 0.8f}, {"lost", T::sadness, 0.6f},
    {"lose", T::sadness, 0.6f}, {"died", T::sadness}, {"death", T::sadness},
    {"dead", T::sadness, 0.8f}, {"gloomy", T::sadness}, {"upset", T::sadness, 0.7f},
    {"sorrow", T::sadness}, {"tragic", T::sadness}, {"unfortunate", T::sadness, 0.7f},
    {"hopeless", T::sadness},
    {"broke my heart", T::sadness, 1.2f}, {"awful", T::sadness, 0.7f}, {"terrible", T::sadness, 0.7f},
    {"bad", T::sadness, 0.5f}, {"failed", T::sadness, 0.7f}, {"fail", T::sadness, 0.6f},
    // anger
    {"angry", T::anger}, {"angrier", T::anger}, {"anger", T::anger}, {"mad", T::anger},
    {"furious", T::anger}, {"rage", T::anger}, {"annoyed", T::anger}, {"annoying", T::anger},
    {"irritated", T::anger}, {"irritating", T::anger}, {"hate", T::anger}, {"hated", T::anger},
    {"outraged", T::anger}, {"outrageous", T::anger}, {"livid", T::anger}, {"frustrated", T::anger},
    {"frustrating", T::anger}, {"fed up", T::anger}, {"unacceptable", T::anger},
    {"damn", T::anger}, {"stupid", T::anger, 0.8f}, {"idiot", T::anger}, {"ridiculous", T::anger, 0.8f},
    {"pissed", T::anger}, {"enraged", T::anger}, {"resent", T::anger}, {"hostile", T::anger},
    {"shut up", T::anger}, {"how dare", T::anger, 1.2f}, {"sick of", T::anger},
    // fear
    {"afraid", T::fear}, {"scared", T::fear}, {"scary", T::fear}, {"fear", T::fear},
    {"frightened", T::fear}, {"frightening", T::fear}, {"terrified", T::fear},
    {"terrifying", T::fear}, {"worried", T::fear}, {"worry", T::fear}, {"anxious", T::fear},
    {"nervous", T::fear}, {"panic", T::fear}, {"horror", T::fear}, {"dread", T::fear},
    {"danger", T::fear}, {"dangerous", T::fear}, {"threat", T::fear, 0.8f}, {"alarmed", T::fear},
    {"creepy", T::fear}, {"uneasy", T::fear, 0.8f}, {"tense", T::fear, 0.6f},
    {"trembling", T::fear}, {"shaking", T::fear, 0.6f}, {"petrified", T::fear}, {"spooky", T::fear},
    // surprise
    {"surprised", T::surprise}, {"surprise", T::surprise}, {"surprising", T::surprise},
    {"amazed", T::surprise}, {"astonished", T::surprise}, {"astonishing", T::surprise},
    {"shocked", T::surprise}, {"shocking", T::surprise}, {"wow", T::surprise}, {"whoa", T::surprise},
    {"unbelievable", T::surprise}, {"incredible", T::surprise, 0.8f}, {"unexpected", T::surprise},
    {"suddenly", T::surprise, 0.6f}, {"stunned", T::surprise}, {"can't believe", T::surprise},
    {"cannot believe", T::surprise}, {"oh my god", T::surprise}, {"oh my", T::surprise},
    {"no way", T::surprise, 0.6f}, {"what a", T::surprise, 0.5f}, {"startled", T::surprise},
    {"speechless", T::surprise}, {"believe it", T::surprise, 0.3f}, {"omg", T::surprise},
    // disgust
    {"disgusting", T::disgust}, {"disgusted", T::disgust}, {"disgust", T::disgust},
    {"gross", T::disgust}, {"yuck", T::disgust}, {"eww", T::disgust}, {"ew", T::disgust},
    {"nasty", T::disgust}, {"revolting", T::disgust}, {"repulsive", T::disgust},
    {"vile", T::disgust}, {"filthy", T::disgust}, {"rotten", T::disgust}, {"sickening", T::disgust},
    {"stinks", T::disgust}, {"smells", T::disgust, 0.3f}, {"awful smell", T::disgust, 1.2f},
    {"nauseating", T::disgust}, {"repugnant", T::disgust}, {"horrible", T::disgust, 0.6f},
    {"dirty", T::disgust, 0.7f}, {"slimy", T::disgust}, {"moldy", T::disgust}, {"stench", T::disgust},
};

constexpr EmotionEntry kMandarin[] = {
    // happiness
    {"高兴", T::happiness}, {"开心", T::happiness}, {"快乐", T::happiness}, {"幸福", T::happiness},
    {"喜欢", T::happiness, 0.7f}, {"爱", T::happiness, 0.8f}, {"棒", T::happiness},
    {"太好了", T::happiness, 1.2f}, {"好极了", T::happiness, 1.2f}, {"愉快", T::happiness},
    {"兴奋", T::happiness}, {"激动", T::happiness, 0.7f}, {"满意", T::happiness, 0.8f},
    {"欢乐", T::happiness}, {"喜悦", T::happiness}, {"笑", T::happiness, 0.8f},
    {"哈哈", T::happiness}, {"美好", T::happiness, 0.8f}, {"精彩", T::happiness, 0.8f},
    {"恭喜", T::happiness}, {"祝贺", T::happiness}, {"漂亮", T::happiness, 0.7f},
    {"好玩", T::happiness}, {"有趣", T::happiness, 0.7f}, {"骄傲", T::happiness, 0.8f},
    {"欣慰", T::happiness}, {"舒服", T::happiness, 0.7f}, {"优秀", T::happiness, 0.7f},
    {"完美", T::happiness, 0.8f}, {"喜", T::happiness, 0.6f}, {"乐", T::happiness, 0.6f},
    {"好", T::happiness, 0.4f}, {"感谢", T::happiness, 0.4f}, {"谢谢", T::happiness, 0.4f}, {"谢谢你", T::happiness, 0.4f}, {"非常感谢", T::happiness, 0.6f},
    {"谢谢你们", T::happiness, 0.4f}, {"谢谢大家", T::happiness, 0.4f}, {"谢谢您", T::happiness, 0.4f},
    {"不错", T::happiness, 0.7f}, {"厉害", T::happiness, 0.6f}, {"享受", T::happiness}, {"赢", T::happiness, 0.8f}, {"赢了", T::happiness},
    {"美", T::happiness, 0.8f}, {"真好", T::happiness}, {"太棒了", T::happiness, 1.2f},
    // sadness
    {"难过", T::sadness}, {"伤心", T::sadness}, {"悲伤", T::sadness}, {"哭", T::sadness},
    {"失望", T::sadness}, {"遗憾", T::sadness}, {"可惜", T::sadness, 0.8f}, {"痛苦", T::sadness},
    {"孤独", T::sadness}, {"寂寞", T::sadness}, {"悲哀", T::sadness}, {"沮丧", T::sadness},
    {"郁闷", T::sadness}, {"心碎", T::sadness}, {"想念", T::sadness, 0.6f}, {"思念", T::sadness, 0.6f},
    {"去世", T::sadness}, {"死", T::sadness, 0.8f}, {"对不起", T::sadness, 0.7f},
    {"抱歉", T::sadness, 0.7f}, {"不幸", T::sadness}, {"悲惨", T::sadness}, {"眼泪", T::sadness},
    {"流泪", T::sadness}, {"难受", T::sadness}, {"伤感", T::sadness}, {"失去", T::sadness, 0.7f},
    {"糟糕", T::sadness, 0.6f}, {"惨", T::sadness, 0.8f}, {"累", T::sadness, 0.4f},
    // anger
    {"生气", T::anger}, {"愤怒", T::anger}, {"气死", T::anger, 1.2f}, {"恼火", T::anger},
    {"可恶", T::anger}, {"混蛋", T::anger}, {"讨厌", T::anger, 0.8f}, {"烦", T::anger, 0.8f},
    {"烦死", T::anger, 1.2f}, {"火大", T::anger}, {"发火", T::anger}, {"受够", T::anger},
    {"气愤", T::anger}, {"愤慨", T::anger}, {"闭嘴", T::anger}, {"该死", T::anger},
    {"滚", T::anger}, {"岂有此理", T::anger, 1.2f}, {"不像话", T::anger}, {"恨", T::anger},
    {"暴躁", T::anger}, {"发怒", T::anger}, {"怒", T::anger}, {"不满", T::anger, 0.7f},
    // fear
    {"害怕", T::fear}, {"恐惧", T::fear}, {"担心", T::fear}, {"紧张", T::fear, 0.8f},
    {"吓", T::fear}, {"吓人", T::fear}, {"可怕", T::fear}, {"恐怖", T::fear}, {"怕", T::fear},
    {"危险", T::fear}, {"惊恐", T::fear}, {"不安", T::fear, 0.8f}, {"慌", T::fear},
    {"慌张", T::fear}, {"发抖", T::fear}, {"担忧", T::fear}, {"焦虑", T::fear}, {"吓死", T::fear, 1.2f},
    {"救命", T::fear, 1.2f}, {"胆小", T::fear, 0.6f}, {"惊慌", T::fear},
    // surprise
    {"惊讶", T::surprise}, {"吃惊", T::surprise}, {"没想到", T::surprise}, {"居然", T::surprise},
    {"竟然", T::surprise}, {"天哪", T::surprise}, {"天啊", T::surprise}, {"哇", T::surprise},
    {"震惊", T::surprise}, {"意外", T::surprise}, {"惊喜", T::surprise, 0.8f},
    {"不敢相信", T::surprise}, {"难以置信", T::surprise}, {"不可思议", T::surprise},
    {"想不到", T::surprise}, {"真的吗", T::surprise, 0.8f}, {"突然", T::surprise, 0.6f},
    {"我的天", T::surprise}, {"奇怪", T::surprise, 0.6f}, {"惊奇", T::surprise},
    // disgust
    {"恶心", T::disgust}, {"厌恶", T::disgust}, {"反感", T::disgust}, {"脏", T::disgust, 0.8f},
    {"臭", T::disgust}, {"呸", T::disgust}, {"讨厌死", T::disgust}, {"难闻", T::disgust},
    {"令人作呕", T::disgust, 1.2f}, {"腐烂", T::disgust}, {"肮脏", T::disgust},
    {"恶臭", T::disgust}, {"想吐", T::disgust}, {"作呕", T::disgust}, {"变质", T::disgust, 0.8f},
    {"发霉", T::disgust}, {"难吃", T::disgust}, {"嫌弃", T::disgust},
};

constexpr Booster kEnglishBoosters[] = {
    {"very", 0.293f}, {"really", 0.293f}, {"so", 0.293f}, {"extremely", 0.4f},
    {"incredibly", 0.4f}, {"totally", 0.293f}, {"completely", 0.293f}, {"absolutely", 0.35f},
    {"truly", 0.293f}, {"super", 0.293f}, {"deeply", 0.293f}, {"terribly", 0.35f},
    {"utterly", 0.35f}, {"especially", 0.293f}, {"highly", 0.293f}, {"too", 0.2f},
    {"such", 0.2f}, {"quite", 0.15f}, {"most", 0.293f}, {"more", 0.15f}, {"much", 0.15f},
    {"kind of", -0.293f}, {"sort of", -0.293f}, {"somewhat", -0.293f}, {"slightly", -0.293f},
    {"a bit", -0.293f}, {"a little", -0.293f}, {"barely", -0.35f}, {"hardly", -0.35f},
    {"partly", -0.293f}, {"almost", -0.2f},
};

constexpr Booster kMandarinBoosters[] = {
    {"非常", 0.4f}, {"太", 0.35f}, {"特别", 0.35f}, {"真", 0.293f}, {"真的", 0.293f},
    {"超", 0.35f}, {"超级", 0.4f}, {"十分", 0.35f}, {"极", 0.4f}, {"极其", 0.4f},
    {"好", 0.2f}, {"最", 0.35f}, {"相当", 0.25f}, {"很", 0.15f}, {"挺", 0.1f},
    {"格外", 0.3f}, {"实在", 0.25f}, {"有点", -0.293f}, {"有点儿", -0.293f},
    {"稍微", -0.293f}, {"一点", -0.2f}, {"略", -0.293f},
};

constexpr std::string_view kEnglishNegators[] = {
    "not", "no", "never", "nor", "neither", "without", "cannot", "nobody", "nothing",
    "none", "nowhere", "hardly", "barely", "rarely", "seldom", "ain't", "isn't", "aren't",
    "wasn't", "weren't", "don't", "doesn't", "didn't", "can't", "couldn't", "won't",
    "wouldn't", "shouldn't", "haven't", "hasn't", "hadn't", "mustn't", "needn't", "dont",
    "cant", "wont", "isnt", "didnt", "doesnt"};
constexpr std::string_view kMandarinNegators[] = {
    "不", "没", "没有", "别", "不要", "未", "无", "并不", "从不", "绝不", "不是", "从没",
    "从来不", "毫不", "并没有", "不太", "不怎么", "不会", "没什么", "一点也不", "一点都不"};

constexpr std::string_view kEnglishContrasts[] = {"but", "however", "yet", "although", "though"};
constexpr std::string_view kMandarinContrasts[] = {"但是", "可是", "不过", "但", "然而", "却"};

constexpr std::string_view kEnglishEmphasis[] = {
    "important", "crucial", "essential", "vital", "critical", "must", "never", "absolutely",
    "definitely", "certainly", "really", "very", "extremely", "seriously", "especially",
    "above all", "listen", "remember", "pay attention", "key"};
constexpr std::string_view kMandarinEmphasis[] = {
    "重要", "关键", "必须", "一定", "务必", "千万", "绝对", "确实", "尤其", "特别", "非常",
    "注意", "记住", "真的", "十分"};

}  // namespace

std::span<const EmotionEntry> english_emotion_entries() { return kEnglish; }
std::span<const EmotionEntry> mandarin_emotion_entries() { return kMandarin; }
std::span<const Booster> english_boosters() { return kEnglishBoosters; }
std::span<const Booster> mandarin_boosters() { return kMandarinBoosters; }
std::span<const std::string_view> english_negators() { return kEnglishNegators; }
std::span<const std::string_view> mandarin_negators() { return kMandarinNegators; }
std::span<const std::string_view> english_contrasts() { return kEnglishContrasts; }
std::span<const std::string_view> mandarin_contrasts() { return kMandarinContrasts; }
std::span<const std::string_view> english_emphasis_words() { return kEnglishEmphasis; }
std::span<const std::string_view> mandarin_emphasis_words() { return kMandarinEmphasis; }

}  // namespace orate::text::detail
