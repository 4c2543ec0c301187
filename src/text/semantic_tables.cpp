// The project's own semantic lexicons for the 24 gesture kinds, English and Mandarin.
// Numbers 1-5 in digits, words and ordinals are recognised by value (semantic.cpp), so only
// their irregular forms are listed here.
#include "tables.hpp"

namespace orate::text::detail {

namespace {

using K = SemanticKind;
using R = Rule;

constexpr SemanticEntry kEnglish[] = {
    // numbers (beyond what number_value gives)
    {"once", K::one}, {"single", K::one}, {"a single", K::one, R::always, 1},
    {"first of all", K::one}, {"twice", K::two}, {"double", K::two}, {"a pair of", K::two, R::always, 1},
    {"a couple of", K::two, R::always, 1}, {"both", K::two}, {"thrice", K::three}, {"triple", K::three},
    {"quadruple", K::four}, {"one", K::one, R::one}, {"second", K::two, R::second},
    {"no one", K::one, R::always, 0, true}, {"one another", K::one, R::always, 0, true},
    {"every one", K::one, R::always, 0, true},
    // directions
    {"left", K::left, R::direction}, {"leftward", K::left}, {"leftwards", K::left},
    {"left-hand", K::left}, {"right", K::right, R::direction}, {"rightward", K::right},
    {"rightwards", K::right}, {"right-hand", K::right},
    {"up", K::up, R::up}, {"upward", K::up}, {"upwards", K::up}, {"upstairs", K::up},
    {"above", K::up}, {"overhead", K::up}, {"raise", K::up}, {"raised", K::up}, {"raising", K::up},
    {"rise", K::up}, {"rises", K::up}, {"rising", K::up}, {"rose", K::up}, {"lift", K::up},
    {"lifted", K::up}, {"climb", K::up}, {"climbed", K::up}, {"climbing", K::up},
    {"higher", K::up}, {"highest", K::up}, {"skyward", K::up},
    {"down", K::down, R::down}, {"downward", K::down}, {"downwards", K::down},
    {"downstairs", K::down}, {"below", K::down}, {"beneath", K::down}, {"underneath", K::down},
    {"lower", K::down}, {"lowered", K::down}, {"lowest", K::down}, {"drop", K::down},
    {"dropped", K::down}, {"fall", K::down}, {"fell", K::down}, {"falling", K::down},
    {"sink", K::down}, {"sank", K::down},
    {"forward", K::forward}, {"forwards", K::forward}, {"ahead", K::forward},
    {"onward", K::forward}, {"onwards", K::forward}, {"in front of", K::forward, R::always, 1},
    {"in front", K::forward, R::always, 1}, {"the front", K::forward, R::always, 1},
    {"advance", K::forward}, {"over there", K::forward, R::always, 1},
    {"out there", K::forward, R::always, 1}, {"that way", K::forward, R::always, 1},
    {"look forward to", K::forward, R::always, 0, true},
    {"looking forward to", K::forward, R::always, 0, true},
    {"backward", K::backward}, {"backwards", K::backward}, {"back", K::backward, R::back},
    {"behind", K::backward}, {"rear", K::backward}, {"reverse", K::backward},
    {"retreat", K::backward}, {"step back", K::backward, R::always, 1},
    {"back up", K::backward, R::always, 0, true},
    // people and place
    {"i", K::self}, {"me", K::self}, {"my", K::self}, {"mine", K::self}, {"myself", K::self},
    {"we", K::self}, {"us", K::self}, {"our", K::self}, {"ours", K::self},
    {"ourselves", K::self}, {"let's", K::self},
    {"you", K::you}, {"your", K::you}, {"yours", K::you}, {"yourself", K::you},
    {"yourselves", K::you}, {"y'all", K::you}, {"you guys", K::you},
    {"here", K::here}, {"over here", K::here, R::always, 1}, {"right here", K::here, R::always, 1},
    {"this place", K::here, R::always, 1}, {"hither", K::here},
    // size
    {"big", K::big}, {"bigger", K::big}, {"biggest", K::big}, {"large", K::big},
    {"larger", K::big}, {"largest", K::big}, {"huge", K::big}, {"enormous", K::big},
    {"giant", K::big}, {"gigantic", K::big}, {"vast", K::big}, {"massive", K::big},
    {"immense", K::big}, {"colossal", K::big}, {"wide", K::big}, {"broad", K::big},
    {"tremendous", K::big}, {"tall", K::big}, {"taller", K::big}, {"jumbo", K::big},
    {"small", K::small}, {"smaller", K::small}, {"smallest", K::small}, {"little", K::small},
    {"tiny", K::small}, {"teeny", K::small}, {"minuscule", K::small}, {"miniature", K::small},
    {"mini", K::small}, {"petite", K::small}, {"narrow", K::small}, {"microscopic", K::small},
    {"compact", K::small}, {"a little bit", K::small, R::always, 2}, {"a bit", K::small, R::always, 1},
    {"a little", K::small, R::always, 1},
    // answers
    {"yes", K::yes}, {"yeah", K::yes}, {"yep", K::yes}, {"yup", K::yes}, {"aye", K::yes},
    {"agree", K::yes}, {"agreed", K::yes}, {"of course", K::yes, R::always, 1},
    {"sure", K::yes, R::standalone}, {"okay", K::yes, R::standalone}, {"ok", K::yes, R::standalone},
    {"absolutely", K::yes, R::standalone}, {"certainly", K::yes, R::standalone},
    {"definitely", K::yes, R::standalone}, {"exactly", K::yes, R::standalone},
    {"indeed", K::yes, R::standalone}, {"correct", K::yes, R::standalone},
    {"that's right", K::yes, R::always, 1}, {"that's correct", K::yes, R::always, 1},
    {"you're right", K::yes, R::always, 1}, {"all right", K::yes, R::standalone, 1},
    {"no", K::no}, {"nope", K::no}, {"nah", K::no}, {"never", K::no}, {"disagree", K::no},
    {"no way", K::no}, {"not at all", K::no, R::always, 2}, {"of course not", K::no, R::always, 2},
    {"absolutely not", K::no, R::always, 1}, {"certainly not", K::no, R::always, 1},
    {"definitely not", K::no, R::always, 1},
    {"no problem", K::no, R::always, 0, true}, {"no matter", K::no, R::always, 0, true},
    {"no doubt", K::no, R::always, 0, true}, {"no longer", K::no, R::always, 0, true},
    // social
    {"hello", K::greeting}, {"hi", K::greeting}, {"hey", K::greeting}, {"howdy", K::greeting},
    {"hiya", K::greeting}, {"greetings", K::greeting}, {"welcome", K::greeting},
    {"good morning", K::greeting, R::always, 1}, {"good afternoon", K::greeting, R::always, 1},
    {"good evening", K::greeting, R::always, 1}, {"nice to meet you", K::greeting, R::always, 1},
    {"how are you", K::greeting, R::always, 0}, {"you're welcome", K::greeting, R::always, 0, true},
    {"you are welcome", K::greeting, R::always, 0, true},
    {"bye", K::farewell}, {"goodbye", K::farewell}, {"good-bye", K::farewell},
    {"bye-bye", K::farewell}, {"farewell", K::farewell}, {"good night", K::farewell, R::always, 1},
    {"see you", K::farewell, R::phrase_initial, 0}, {"see ya", K::farewell, R::phrase_initial, 0},
    {"take care", K::farewell, R::standalone, 0}, {"so long", K::farewell, R::standalone, 1},
    {"thanks", K::thanks}, {"thank", K::thanks}, {"thank you", K::thanks},
    {"thankful", K::thanks}, {"grateful", K::thanks}, {"appreciate", K::thanks},
    {"appreciated", K::thanks}, {"gratitude", K::thanks}, {"cheers", K::thanks, R::standalone},
    // questions
    {"what", K::question, R::wh_question}, {"why", K::question, R::wh_question},
    {"where", K::question, R::wh_question}, {"when", K::question, R::wh_question},
    {"who", K::question, R::wh_question}, {"whom", K::question, R::wh_question},
    {"whose", K::question, R::wh_question}, {"which", K::question, R::wh_question},
    {"how", K::question, R::wh_question}, {"what's", K::question, R::wh_question},
    {"where's", K::question, R::wh_question}, {"who's", K::question, R::wh_question},
    {"how's", K::question, R::wh_question}, {"why's", K::question, R::wh_question},
    {"what's up", K::greeting, R::always, 0}, {"oh my god", K::question, R::always, 0, true},
    {"oh my", K::question, R::always, 0, true}, {"my god", K::question, R::always, 0, true},
    // emphasis
    {"very", K::emphasis}, {"really", K::emphasis}, {"extremely", K::emphasis},
    {"incredibly", K::emphasis}, {"totally", K::emphasis}, {"completely", K::emphasis},
    {"truly", K::emphasis}, {"seriously", K::emphasis}, {"especially", K::emphasis},
    {"particularly", K::emphasis}, {"highly", K::emphasis}, {"super", K::emphasis},
    {"so", K::emphasis, R::intensifier}, {"such", K::emphasis, R::intensifier},
    {"important", K::emphasis}, {"crucial", K::emphasis}, {"essential", K::emphasis},
    {"vital", K::emphasis}, {"critical", K::emphasis}, {"must", K::emphasis},
    {"utterly", K::emphasis}, {"deeply", K::emphasis}, {"remarkably", K::emphasis},
    {"exceptionally", K::emphasis}, {"above all", K::emphasis, R::always, 1},
    {"most of all", K::emphasis, R::always, 0},
    // stop
    {"stop", K::stop}, {"halt", K::stop}, {"freeze", K::stop}, {"cease", K::stop},
    {"wait", K::stop, R::phrase_initial}, {"hold on", K::stop, R::phrase_initial, 0},
    {"hang on", K::stop, R::phrase_initial, 0}, {"enough", K::stop, R::standalone},
    {"that's enough", K::stop, R::always, 1}, {"stay", K::stop, R::phrase_initial},
    {"can't wait", K::stop, R::always, 0, true}, {"cannot wait", K::stop, R::always, 0, true},
};

constexpr SemanticEntry kMandarin[] = {
    // numbers beyond numerals (semantic.cpp reads 一..五, 两, 第N and numeral+classifier)
    {"首先", K::one}, {"单个", K::one}, {"唯一", K::one}, {"其次", K::two}, {"一对", K::two},
    {"两者", K::two}, {"双", K::two}, {"双方", K::two},
    // directions
    {"左", K::left}, {"左边", K::left}, {"左侧", K::left}, {"左面", K::left}, {"向左", K::left, R::always, 0},
    {"往左", K::left}, {"左手", K::left}, {"左转", K::left}, {"向左转", K::left}, {"往左转", K::left}, {"左拐", K::left}, {"左方", K::left},
    {"右", K::right}, {"右边", K::right}, {"右侧", K::right}, {"右面", K::right}, {"向右", K::right},
    {"往右", K::right}, {"右手", K::right}, {"右转", K::right}, {"向右转", K::right}, {"往右转", K::right}, {"右拐", K::right}, {"右方", K::right},
    {"上面", K::up}, {"上边", K::up}, {"上方", K::up}, {"往上", K::up}, {"向上", K::up},
    {"朝上", K::up}, {"上去", K::up}, {"上来", K::up}, {"抬头", K::up}, {"举手", K::up},
    {"举起", K::up}, {"抬起", K::up}, {"上升", K::up}, {"升高", K::up}, {"提高", K::up},
    {"楼上", K::up}, {"天上", K::up}, {"天空", K::up}, {"起来", K::up},
    {"下面", K::down}, {"下边", K::down}, {"下方", K::down}, {"往下", K::down},
    {"向下", K::down}, {"朝下", K::down}, {"下去", K::down}, {"下来", K::down}, {"降低", K::down},
    {"下降", K::down}, {"楼下", K::down}, {"坐下", K::down}, {"蹲下", K::down}, {"放下", K::down},
    {"低头", K::down}, {"地上", K::down}, {"地下", K::down}, {"底下", K::down},
    {"前面", K::forward}, {"前边", K::forward}, {"前方", K::forward}, {"向前", K::forward},
    {"往前", K::forward}, {"前进", K::forward}, {"朝前", K::forward}, {"面前", K::forward},
    {"那里", K::forward}, {"那儿", K::forward}, {"那边", K::forward}, {"远处", K::forward},
    {"后面", K::backward}, {"后边", K::backward}, {"后方", K::backward}, {"向后", K::backward},
    {"往后", K::backward}, {"后退", K::backward}, {"背后", K::backward}, {"身后", K::backward},
    {"朝后", K::backward}, {"倒退", K::backward}, {"回去", K::backward},
    // people and place
    {"我", K::self}, {"我们", K::self}, {"咱", K::self}, {"咱们", K::self}, {"俺", K::self},
    {"本人", K::self}, {"我自己", K::self}, {"自己", K::self, R::always, 0, true},
    {"你", K::you}, {"您", K::you}, {"你们", K::you}, {"妳", K::you}, {"你自己", K::you},
    {"这里", K::here}, {"这儿", K::here}, {"这边", K::here}, {"此处", K::here}, {"此地", K::here},
    {"这个地方", K::here},
    // size
    {"大", K::big}, {"很大", K::big}, {"巨大", K::big}, {"庞大", K::big}, {"宽", K::big},
    {"宽大", K::big}, {"广阔", K::big}, {"辽阔", K::big}, {"大型", K::big}, {"宏大", K::big},
    {"硕大", K::big}, {"高大", K::big}, {"更大", K::big}, {"最大", K::big}, {"大大", K::big},
    {"小", K::small}, {"很小", K::small}, {"微小", K::small}, {"细小", K::small},
    {"渺小", K::small}, {"小小", K::small}, {"一点点", K::small}, {"窄", K::small},
    {"迷你", K::small}, {"小型", K::small}, {"矮小", K::small}, {"更小", K::small},
    {"最小", K::small}, {"一点儿", K::small}, {"一点", K::small},
    // answers
    {"是的", K::yes}, {"没错", K::yes}, {"同意", K::yes}, {"当然", K::yes}, {"对的", K::yes},
    {"好的", K::yes, R::standalone}, {"对", K::yes, R::standalone}, {"好", K::yes, R::standalone},
    {"行", K::yes, R::standalone}, {"是", K::yes, R::standalone}, {"嗯", K::yes, R::standalone},
    {"对啊", K::yes}, {"是啊", K::yes}, {"可以", K::yes, R::standalone}, {"当然可以", K::yes},
    {"不行", K::no}, {"没门", K::no}, {"绝不", K::no}, {"决不", K::no}, {"从不", K::no},
    {"不可能", K::no}, {"不", K::no, R::standalone}, {"不是", K::no, R::standalone},
    {"没有", K::no, R::standalone}, {"不对", K::no, R::standalone}, {"不用", K::no, R::standalone},
    {"不要", K::no, R::standalone}, {"不同意", K::no}, {"当然不", K::no},
    // social
    {"你好", K::greeting}, {"您好", K::greeting}, {"大家好", K::greeting}, {"你们好", K::greeting},
    {"早上好", K::greeting}, {"早安", K::greeting}, {"晚上好", K::greeting}, {"下午好", K::greeting},
    {"嗨", K::greeting}, {"哈喽", K::greeting}, {"欢迎", K::greeting}, {"欢迎光临", K::greeting}, {"喂", K::greeting, R::standalone},
    {"早", K::greeting, R::standalone}, {"幸会", K::greeting},
    {"再见", K::farewell}, {"拜拜", K::farewell}, {"回头见", K::farewell}, {"明天见", K::farewell},
    {"晚安", K::farewell}, {"告辞", K::farewell}, {"一路顺风", K::farewell}, {"慢走", K::farewell},
    {"保重", K::farewell}, {"下次见", K::farewell}, {"再会", K::farewell},
    {"谢谢", K::thanks}, {"感谢", K::thanks}, {"多谢", K::thanks}, {"谢了", K::thanks},
    {"感激", K::thanks}, {"谢谢你", K::thanks}, {"谢谢您", K::thanks}, {"谢谢你们", K::thanks},
    {"谢谢大家", K::thanks}, {"感谢你", K::thanks}, {"感谢大家", K::thanks}, {"非常感谢", K::thanks, R::always, 1},
    {"不客气", K::thanks, R::always, 0, true}, {"不用谢", K::thanks, R::always, 0, true},
    // questions
    {"什么", K::question, R::wh_question}, {"为什么", K::question, R::wh_question},
    {"怎么", K::question, R::wh_question}, {"怎么样", K::question, R::wh_question},
    {"怎样", K::question, R::wh_question}, {"哪", K::question, R::wh_question},
    {"哪里", K::question, R::wh_question}, {"哪儿", K::question, R::wh_question},
    {"哪个", K::question, R::wh_question}, {"哪位", K::question, R::wh_question},
    {"什么时候", K::question, R::wh_question}, {"为何", K::question, R::wh_question}, {"谁", K::question, R::wh_question},
    {"几", K::question, R::wh_question}, {"多少", K::question, R::wh_question},
    {"是否", K::question, R::wh_question}, {"难道", K::question, R::wh_question},
    {"吗", K::question, R::question_particle}, {"呢", K::question, R::question_particle},
    {"么", K::question, R::question_particle},
    // emphasis
    {"非常", K::emphasis}, {"特别", K::emphasis}, {"十分", K::emphasis}, {"极其", K::emphasis},
    {"真的", K::emphasis}, {"确实", K::emphasis}, {"一定", K::emphasis}, {"务必", K::emphasis},
    {"绝对", K::emphasis}, {"千万", K::emphasis}, {"尤其", K::emphasis}, {"太", K::emphasis},
    {"超级", K::emphasis}, {"最", K::emphasis}, {"重要", K::emphasis}, {"关键", K::emphasis},
    {"真", K::emphasis}, {"极", K::emphasis}, {"必须", K::emphasis}, {"格外", K::emphasis},
    {"相当", K::emphasis}, {"实在", K::emphasis}, {"真好", K::emphasis},
    {"太好了", K::emphasis}, {"太棒了", K::emphasis},
    // stop
    {"停", K::stop}, {"停下", K::stop}, {"停止", K::stop}, {"住手", K::stop}, {"别动", K::stop},
    {"等等", K::stop}, {"等一下", K::stop}, {"等一等", K::stop}, {"够了", K::stop},
    {"打住", K::stop}, {"暂停", K::stop}, {"停下来", K::stop}, {"别说了", K::stop},
    {"站住", K::stop}, {"慢着", K::stop},
};

}  // namespace

std::span<const SemanticEntry> english_semantic_entries() { return kEnglish; }
std::span<const SemanticEntry> mandarin_semantic_entries() { return kMandarin; }

bool negation_cancels(SemanticKind kind) {
  switch (kind) {
    case K::big: case K::small: case K::yes: case K::stop: case K::emphasis: case K::thanks:
    case K::greeting: case K::farewell:
      return true;
    default:
      return false;
  }
}

}  // namespace orate::text::detail
